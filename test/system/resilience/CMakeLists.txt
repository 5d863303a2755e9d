# The resilience suite (docs/resilience.md): real flights with injected faults (kill -9, SIGSTOP,
# link outages, loss and jitter, a dead discovery server, a rogue writer), one ctest that prints the
# table. Needs edgefly-rogue (test/tools/rogue) besides the component executables. ~5 minutes.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME system.resilience
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/resilience.py --out ${PROJECT_BINARY_DIR}/resilience/table.md)
set_tests_properties(system.resilience PROPERTIES LABELS system TIMEOUT 900 RUN_SERIAL TRUE
  ENVIRONMENT "EDGEFLY_BIN=${PROJECT_BINARY_DIR}/bin")
