# One CMake project serves the plain C++ build (library, tests, install) and
# the Python wheel that scikit-build-core builds from pyproject.toml.
cmake_minimum_required(VERSION 3.18)
# The version is pyproject.toml's: scikit-build-core passes it in; a plain
# CMake build reads it from there too, so it is written in one place.
if(DEFINED SKBUILD_PROJECT_VERSION)
  set(TAYLORIK_VERSION ${SKBUILD_PROJECT_VERSION})
else()
  file(READ ${CMAKE_CURRENT_SOURCE_DIR}/pyproject.toml _pyproject)
  string(REGEX MATCH "\nversion = \"([0-9.]+)\"" _ "${_pyproject}")
  set(TAYLORIK_VERSION ${CMAKE_MATCH_1})
endif()
project(taylorik VERSION ${TAYLORIK_VERSION} LANGUAGES CXX)

option(TAYLORIK_BUILD_PYTHON "Build the taylorik._core Python module" ${SKBUILD})
option(TAYLORIK_BUILD_TESTS "Build the GoogleTest suite (run it with ctest)" OFF)
option(TAYLORIK_BUILD_BENCHMARKS "Build the Google Benchmark programs" OFF)
option(TAYLORIK_BUILD_BENCH_MODULE "Build taylorik._bench, the yardsticks of `taylorik bench`" OFF)
option(TAYLORIK_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
if(TAYLORIK_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(orocos_kdl REQUIRED)   # no imported target: link ${orocos_kdl_LIBRARIES}
find_package(urdfdom REQUIRED)      # ships no version file: ask for none

add_library(taylorik
  cpp/src/flat_chain.cpp
  cpp/src/formula.cpp
  cpp/src/objectives/objectives.cpp
  cpp/src/options.cpp
  cpp/src/plan.cpp
  cpp/src/robot.cpp
  cpp/src/stepper.cpp
  cpp/src/tasks/pose.cpp
  cpp/src/tasks/position.cpp
  cpp/src/urdf_chain.cpp
  cpp/src/workspace.cpp)
add_library(taylorik::taylorik ALIAS taylorik)
set_target_properties(taylorik PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_compile_features(taylorik PUBLIC cxx_std_17)
target_include_directories(taylorik PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/cpp/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# KDL's headers (robot.hpp includes kdl/chain.hpp) by the system path in the
# build tree only, not as a raw path in the installed package's interface
target_include_directories(taylorik SYSTEM PUBLIC $<BUILD_INTERFACE:${orocos_kdl_INCLUDE_DIRS}>)
target_link_libraries(taylorik
  PUBLIC Eigen3::Eigen ${orocos_kdl_LIBRARIES}
  PRIVATE urdfdom::urdfdom_model)
target_compile_options(taylorik PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra>)
if(TAYLORIK_SANITIZE)
  # one instantiation of the loop per task size instead of twelve: compile time
  target_compile_definitions(taylorik PRIVATE TAYLORIK_DYNAMIC_SIZES_ONLY)
endif()

if(TAYLORIK_BUILD_PYTHON)
  set(PYBIND11_FINDPYTHON ON)
  find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 3 CONFIG REQUIRED)
  pybind11_add_module(_core MODULE cpp/bindings/module.cpp)
  target_link_libraries(_core PRIVATE taylorik::taylorik)
  install(TARGETS _core LIBRARY DESTINATION taylorik COMPONENT python)
  if(TAYLORIK_BUILD_BENCH_MODULE)
    pybind11_add_module(_bench MODULE benchmarks/bench_module.cpp)
    target_link_libraries(_bench PRIVATE taylorik::taylorik)
    target_include_directories(_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/cpp/src)  # the yardsticks' helpers
    install(TARGETS _bench LIBRARY DESTINATION taylorik COMPONENT python)
  endif()
  install(DIRECTORY urdf/ DESTINATION taylorik/urdf COMPONENT python FILES_MATCHING PATTERN "*.urdf")
endif()

if(TAYLORIK_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests/cpp)
endif()

if(TAYLORIK_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()

# Installed C++ package: find_package(taylorik) then link taylorik::taylorik.
install(TARGETS taylorik EXPORT taylorikTargets COMPONENT cpp
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY cpp/include/taylorik DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT cpp)
install(DIRECTORY urdf/ DESTINATION ${CMAKE_INSTALL_DATADIR}/taylorik/urdf COMPONENT cpp)
install(EXPORT taylorikTargets NAMESPACE taylorik:: COMPONENT cpp
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/taylorik)
configure_package_config_file(cmake/taylorikConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/taylorikConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/taylorik)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/taylorikConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/taylorikConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/taylorikConfigVersion.cmake COMPONENT cpp
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/taylorik)
