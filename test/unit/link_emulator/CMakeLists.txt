# edgefly::stats: the statistics the tests measure the link with (the ones every table uses).
add_executable(link_emulator_core_test link_model_test.cpp link_model_wifi_test.cpp)
target_link_libraries(link_emulator_core_test PRIVATE edgefly::link_core edgefly::stats GTest::gtest_main
                      edgefly_warnings)
gtest_discover_tests(link_emulator_core_test PROPERTIES SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]" LABELS unit)
