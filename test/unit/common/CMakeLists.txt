add_executable(common_params_test test_params.cpp)
target_link_libraries(common_params_test PRIVATE edgefly::params GTest::gtest_main edgefly_warnings)
gtest_discover_tests(common_params_test PROPERTIES LABELS unit)

# The DDS Security start-up checks against broken PKIs made at test time (scripts/make-pki, openssl).
add_executable(common_security_test test_security.cpp)
target_link_libraries(common_security_test PRIVATE edgefly::security GTest::gtest_main edgefly_warnings)
target_compile_definitions(common_security_test PRIVATE EDGEFLY_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(common_security_test PROPERTIES LABELS "unit;security")
