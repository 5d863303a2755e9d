add_executable(common_params_test test_params.cpp)
# nlohmann and yaml-cpp: the schema and the printed YAML are parsed back with the libraries that wrote them.
target_link_libraries(common_params_test PRIVATE edgefly::params nlohmann_json::nlohmann_json yaml-cpp GTest::gtest_main
                      edgefly_warnings)
gtest_discover_tests(common_params_test PROPERTIES SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]" LABELS unit)
# Metrics text exposition and clocks/pacing (edgefly_common; no DDS is started).
add_executable(common_metrics_test test_metrics.cpp)
target_link_libraries(common_metrics_test PRIVATE edgefly::common GTest::gtest_main edgefly_warnings)
gtest_discover_tests(common_metrics_test PROPERTIES SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]" LABELS unit)
add_executable(common_clock_test test_clock.cpp)
target_link_libraries(common_clock_test PRIVATE edgefly::common GTest::gtest_main edgefly_warnings)
gtest_discover_tests(common_clock_test PROPERTIES SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]" LABELS unit)
add_executable(common_host_id_test test_host_id.cpp)
target_link_libraries(common_host_id_test PRIVATE edgefly::host_id GTest::gtest_main edgefly_warnings)
gtest_discover_tests(common_host_id_test PROPERTIES SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]" LABELS unit)

# ROS 2 schemas generated from idl/ (the generator, and the table the build embeds).
add_executable(common_ros2_schema_test test_idl_msg.cpp)
target_link_libraries(common_ros2_schema_test PRIVATE edgefly::idl_msg edgefly::ros2 GTest::gtest_main edgefly_warnings)
gtest_discover_tests(common_ros2_schema_test PROPERTIES SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]" LABELS unit)

# The MCAP writer against a reader written from the specification (test-only, zstd + zlib).
add_executable(common_mcap_writer_test test_mcap_writer.cpp)
target_link_libraries(common_mcap_writer_test PRIVATE edgefly::mcap PkgConfig::zstd ZLIB::ZLIB GTest::gtest_main edgefly_warnings)
gtest_discover_tests(common_mcap_writer_test PROPERTIES SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]" LABELS unit)

# Raw (undecoded) samples and the vehicle topic table: the bytes a raw reader keeps decode to what
# was sent (no participant is created; no DDS traffic).
add_executable(common_raw_sample_test test_raw_sample.cpp)
target_link_libraries(common_raw_sample_test PRIVATE edgefly::common GTest::gtest_main edgefly_warnings)
gtest_discover_tests(common_raw_sample_test PROPERTIES SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]" LABELS unit)

# The DDS Security start-up checks against broken PKIs made at test time (scripts/make-pki, openssl).
add_executable(common_security_test test_security.cpp)
target_link_libraries(common_security_test PRIVATE edgefly::security GTest::gtest_main edgefly_warnings)
target_compile_definitions(common_security_test PRIVATE EDGEFLY_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# One ctest process for its 23 cases: the PKI is made once per process (about 18 s), so one ctest per
# case (gtest_discover_tests) made 23 PKIs and took 288 s on a loaded machine.
add_test(NAME unit.common.security COMMAND common_security_test)
set_tests_properties(unit.common.security PROPERTIES LABELS "unit;security" TIMEOUT 600
  SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")

# The wire contract: every message's round trip, the from_msg refusals, the IDL's names.
add_executable(common_convert_test test_convert.cpp)
target_link_libraries(common_convert_test PRIVATE edgefly::convert GTest::gtest_main edgefly_warnings)
target_compile_definitions(common_convert_test PRIVATE EDGEFLY_IDL_DIR="${PROJECT_SOURCE_DIR}/idl")
gtest_discover_tests(common_convert_test PROPERTIES SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]" LABELS unit)

# Summary statistics and the one percentile (NaN over no sample, NaN/Inf skipped and counted).
add_executable(common_stats_test test_stats.cpp test_stats_json.cpp)
target_link_libraries(common_stats_test PRIVATE edgefly::stats GTest::gtest_main edgefly_warnings)
gtest_discover_tests(common_stats_test PROPERTIES SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]" LABELS unit)

# scripts/check-pki: the thin call of edgefly-check-pki (the same security checks) on PKIs made here.
add_test(NAME unit.common.check_pki COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_pki.sh ${PROJECT_SOURCE_DIR}
  ${PROJECT_BINARY_DIR}/bin)
set_tests_properties(unit.common.check_pki PROPERTIES LABELS "unit;security" TIMEOUT 300)

# The Fast DDS 2.9.1 auth race guard is what libfastrtps resolves in an executable linked like the
# components (no participant is created).
add_executable(common_fastdds_auth_guard_test test_fastdds_auth_guard.cpp)
target_link_libraries(common_fastdds_auth_guard_test PRIVATE edgefly::common GTest::gtest_main edgefly_warnings)
gtest_discover_tests(common_fastdds_auth_guard_test PROPERTIES SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]" LABELS unit)
