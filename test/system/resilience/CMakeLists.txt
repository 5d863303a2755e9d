# The resilience suite (docs/resilience.md): real flights with injected faults (kill -9, SIGSTOP,
# link outages, loss and jitter, a dead discovery server, a rogue writer), one ctest that prints the
# table. Needs edgefly-rogue (test/tools/rogue) besides the component executables. ~5 minutes.
# Beside the host-stall monitor (edgefly_timed_test): a case whose only failures are timing checks
# overlapping a measured stall is flown once more by the suite itself; the runner does not re-run it.
edgefly_timed_test(NAME system.resilience
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/resilience.py --out ${PROJECT_BINARY_DIR}/resilience/table.md
  LABELS system TIMEOUT 900 ENVIRONMENT "EDGEFLY_BIN=${PROJECT_BINARY_DIR}/bin")
