find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(taylorik_tests
  test_axes.cpp
  test_formula.cpp
  test_kinematics.cpp
  test_min_eigenvalue.cpp
  test_objectives.cpp
  test_planner.cpp
  test_seven_dof.cpp
  test_stepper.cpp
  test_tasks.cpp
  test_urdf.cpp)
find_package(Threads REQUIRED)
# the loop's internal headers (cpp/src) are tested directly
target_include_directories(taylorik_tests PRIVATE ${PROJECT_SOURCE_DIR}/cpp/src)
target_link_libraries(taylorik_tests PRIVATE taylorik::taylorik GTest::gtest_main Threads::Threads)
target_compile_definitions(taylorik_tests PRIVATE
  TAYLORIK_URDF_DIR="${PROJECT_SOURCE_DIR}/urdf"
  TAYLORIK_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")
gtest_discover_tests(taylorik_tests DISCOVERY_TIMEOUT 60)
