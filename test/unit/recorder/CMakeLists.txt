add_executable(recorder_core_test test_cpu.cpp test_summary.cpp)
target_link_libraries(recorder_core_test PRIVATE edgefly::recorder_core GTest::gtest_main edgefly_warnings)
gtest_discover_tests(recorder_core_test PROPERTIES SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]" LABELS unit)
