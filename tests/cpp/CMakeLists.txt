find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(taylorik_tests
  test_formula.cpp
  test_kinematics.cpp
  test_planner.cpp
  test_urdf.cpp)
find_package(Threads REQUIRED)
target_link_libraries(taylorik_tests PRIVATE taylorik::taylorik GTest::gtest_main Threads::Threads)
target_compile_definitions(taylorik_tests PRIVATE
  TAYLORIK_URDF_DIR="${PROJECT_SOURCE_DIR}/urdf"
  TAYLORIK_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")
gtest_discover_tests(taylorik_tests DISCOVERY_TIMEOUT 60)
