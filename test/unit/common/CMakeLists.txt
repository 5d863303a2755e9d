add_executable(common_params_test test_params.cpp)
target_link_libraries(common_params_test PRIVATE edgefly::params GTest::gtest_main edgefly_warnings)
gtest_discover_tests(common_params_test PROPERTIES LABELS unit)
# Metrics text exposition and clocks/pacing (edgefly_common; no DDS is started).
add_executable(common_metrics_test test_metrics.cpp)
target_link_libraries(common_metrics_test PRIVATE edgefly::common GTest::gtest_main edgefly_warnings)
gtest_discover_tests(common_metrics_test PROPERTIES LABELS unit)
add_executable(common_clock_test test_clock.cpp)
target_link_libraries(common_clock_test PRIVATE edgefly::common GTest::gtest_main edgefly_warnings)
gtest_discover_tests(common_clock_test PROPERTIES LABELS unit)
add_executable(common_host_id_test test_host_id.cpp)
target_link_libraries(common_host_id_test PRIVATE edgefly::host_id GTest::gtest_main edgefly_warnings)
gtest_discover_tests(common_host_id_test PROPERTIES LABELS unit)

# The wire contract: every message's round trip, the from_msg refusals, the IDL's names.
add_executable(common_convert_test test_convert.cpp)
target_link_libraries(common_convert_test PRIVATE edgefly::convert GTest::gtest_main edgefly_warnings)
target_compile_definitions(common_convert_test PRIVATE EDGEFLY_IDL_DIR="${PROJECT_SOURCE_DIR}/idl")
gtest_discover_tests(common_convert_test PROPERTIES LABELS unit)
