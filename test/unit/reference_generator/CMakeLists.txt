# Unit tests of edgefly_reference_core: trajectories, minimum-jerk splines, waypoint files, limits.
add_executable(reference_generator_core_test
  trajectory_test.cpp
  min_jerk_test.cpp
  waypoints_test.cpp
  validate_test.cpp)
target_link_libraries(reference_generator_core_test PRIVATE edgefly::reference_core edgefly::params GTest::gtest_main
  edgefly_warnings)
gtest_discover_tests(reference_generator_core_test PROPERTIES SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]" LABELS unit)
