# Unit tests of the MPC core (label unit): model and residual Jacobians, both backends, controller.
add_executable(edgefly_mpc_unit_tests test_model.cpp test_solvers.cpp test_controller.cpp test_schemes.cpp)
target_link_libraries(edgefly_mpc_unit_tests PRIVATE edgefly::mpc_core edgefly::stats nlohmann_json::nlohmann_json
  GTest::gtest_main edgefly_warnings)
gtest_discover_tests(edgefly_mpc_unit_tests PROPERTIES SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]" LABELS unit DISCOVERY_TIMEOUT 30)

# The solver and controller step allocate nothing (the shared check: operator new and Eigen's heap).
edgefly_add_alloc_test(edgefly_mpc_alloc_tests SOURCES test_no_alloc.cpp RECOMPILE edgefly::mpc_core)

# The input gate of edgefly-mpc and edgefly-mpc-fleet: odometry checks by reason, rate limit, RTT filter.
add_executable(edgefly_mpc_gate_tests test_input_gate.cpp)
target_link_libraries(edgefly_mpc_gate_tests PRIVATE edgefly::mpc_core GTest::gtest_main edgefly_warnings)
gtest_discover_tests(edgefly_mpc_gate_tests PROPERTIES SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]" LABELS unit DISCOVERY_TIMEOUT 30)

# The per-cycle path of both MPC executables (MpcCycle): the same rogue odometry refused by reason,
# and no allocation per cycle (operator new and Eigen's heap, the libraries recompiled to check it).
edgefly_add_alloc_test(edgefly_mpc_cycle_tests SOURCES test_mpc_cycle.cpp
  RECOMPILE edgefly::mpc_core edgefly::mpc_cycle edgefly::convert LINK nlohmann_json::nlohmann_json)

# The relay's applied-input feedback reaching the MPC, and the bump-free return after FALLBACK: the
# two per-cycle paths (RelayCycle, MpcCycle) closed over a simulated link, with the feedback off as
# the control.
if(TARGET edgefly::relay_cycle)  # command_relay is part of this build
  add_executable(edgefly_mpc_feedback_tests test_applied_feedback.cpp)
  target_link_libraries(edgefly_mpc_feedback_tests PRIVATE edgefly::mpc_cycle edgefly::relay_cycle edgefly::stats GTest::gtest_main
    edgefly_warnings)
  gtest_discover_tests(edgefly_mpc_feedback_tests PROPERTIES SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]" LABELS unit
    DISCOVERY_TIMEOUT 30)
endif()
