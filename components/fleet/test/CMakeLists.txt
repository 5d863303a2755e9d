# Unit tests of the fleet core (no DDS).
include(GoogleTest)
add_executable(edgefly_fleet_unit_tests fleet_core_test.cpp)
target_link_libraries(edgefly_fleet_unit_tests PRIVATE edgefly::fleet_core GTest::gtest_main edgefly_warnings)
gtest_discover_tests(edgefly_fleet_unit_tests PROPERTIES SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]" LABELS unit DISCOVERY_TIMEOUT 30)
