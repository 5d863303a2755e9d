# Unit tests of edgefly_launch_core (no processes).
add_executable(edgefly_launch_unit_tests
  expand_test.cpp
  launch_file_test.cpp
  start_order_test.cpp
  exit_policy_test.cpp
  exec_plan_test.cpp
  output_lines_test.cpp)
target_link_libraries(edgefly_launch_unit_tests PRIVATE edgefly_launch_core GTest::gtest_main edgefly_warnings)
gtest_discover_tests(edgefly_launch_unit_tests PROPERTIES SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]" LABELS unit)
