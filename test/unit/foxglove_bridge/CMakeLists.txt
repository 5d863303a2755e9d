add_executable(foxglove_core_test test_protocol.cpp test_session.cpp)
target_link_libraries(foxglove_core_test PRIVATE edgefly::foxglove_core nlohmann_json::nlohmann_json GTest::gtest_main
  edgefly_warnings)
gtest_discover_tests(foxglove_core_test PROPERTIES LABELS unit)
