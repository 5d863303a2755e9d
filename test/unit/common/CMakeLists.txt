add_executable(common_params_test test_params.cpp)
target_link_libraries(common_params_test PRIVATE edgefly::params GTest::gtest_main edgefly_warnings)
gtest_discover_tests(common_params_test PROPERTIES LABELS unit)
# Metrics text exposition (edgefly_common; no DDS is started).
add_executable(common_metrics_test test_metrics.cpp)
target_link_libraries(common_metrics_test PRIVATE edgefly::common GTest::gtest_main edgefly_warnings)
gtest_discover_tests(common_metrics_test PROPERTIES LABELS unit)
