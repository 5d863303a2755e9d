# Integration tests of edgefly-launch: they run the real binary on small sh launch files (no DDS).
add_executable(edgefly_launch_integration_tests launch_integration_test.cpp)
target_link_libraries(edgefly_launch_integration_tests PRIVATE GTest::gtest_main edgefly_warnings)
target_compile_definitions(edgefly_launch_integration_tests PRIVATE
  EDGEFLY_LAUNCH_BIN="$<TARGET_FILE:edgefly-launch>")
add_dependencies(edgefly_launch_integration_tests edgefly-launch)
gtest_discover_tests(edgefly_launch_integration_tests
  PROPERTIES SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]" LABELS integration TIMEOUT 30)
