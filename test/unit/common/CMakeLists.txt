add_executable(common_params_test test_params.cpp)
target_link_libraries(common_params_test PRIVATE edgefly::params GTest::gtest_main edgefly_warnings)
gtest_discover_tests(common_params_test PROPERTIES SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]" LABELS unit)
