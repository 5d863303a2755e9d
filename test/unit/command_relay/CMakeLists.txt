# Unit tests of edgefly_relay_core: failsafe timelines, limits, fallback/land on a point mass, timing chain.
add_executable(command_relay_core_test
  relay_test_support.hpp
  relay_timeline_test.cpp
  relay_failsafe_test.cpp
  loop_timing_test.cpp
  relay_params_test.cpp
  relay_playback_test.cpp)
target_link_libraries(command_relay_core_test PRIVATE edgefly::relay_core edgefly::params GTest::gtest_main edgefly_warnings)
gtest_discover_tests(command_relay_core_test PROPERTIES SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]" LABELS unit)
