# Unit tests of the vehicle simulator core (no DDS): URDF loading, physics against closed-form
# answers, attitude-controller response, command admission and robustness.
add_executable(state_publisher_core_test
  test_urdf_loader.cpp
  test_dynamics.cpp
  test_attitude_controller.cpp
  test_vehicle.cpp)
target_link_libraries(state_publisher_core_test PRIVATE edgefly::vehicle_core GTest::gtest_main edgefly_warnings)
target_compile_definitions(state_publisher_core_test PRIVATE EDGEFLY_URDF_DIR="${PROJECT_SOURCE_DIR}/bringup/urdf")
gtest_discover_tests(state_publisher_core_test TEST_PREFIX "state_publisher." PROPERTIES SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]" LABELS unit)
