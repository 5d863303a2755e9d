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

# The per-cycle path of edgefly-command-relay and of the fleet simulator's relays (RelayCycle):
# no allocation per cycle (operator new and Eigen's heap, the libraries recompiled to check it).
edgefly_add_alloc_test(command_relay_cycle_test SOURCES test_relay_cycle.cpp
  RECOMPILE edgefly::relay_core edgefly::relay_cycle edgefly::convert)
