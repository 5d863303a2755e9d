# edgefly_timed_test: registers a timed integration or system test through test/tools/timed_test.py,
# which runs edgefly-stall-monitor beside it (EDGEFLY_STALL_LOG), flies it once more when its verdict
# exits 3 (STALL: every failed check was a timing check overlapping a measured host stall), and writes
# the STALL lines to the run's summary ($EDGEFLY_TEST_SUMMARY, default build/Testing/edgefly-summary.txt).
# Exit protocol of the command: 0 pass, 1 FAIL, 3 STALL, 77 SKIP (ctest shows it as skipped).
#
#   edgefly_timed_test(NAME name COMMAND cmd [args...]
#                      [LABELS label...] [TIMEOUT seconds-per-attempt] [ENVIRONMENT VAR=value...]
#                      [WORKING_DIRECTORY dir])
#
# TIMEOUT is one attempt's budget (the runner ends an attempt that overruns it: a FAIL); ctest's own
# TIMEOUT is set to two attempts plus a minute. Every timed test is RUN_SERIAL: one flight at a time
# on the 2-core host. Example (test/system/security/CMakeLists.txt):
#   edgefly_timed_test(NAME system.security.circle COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/secure_loop.sh circle
#                      LABELS system security TIMEOUT 300 ENVIRONMENT "EDGEFLY_BIN=${PROJECT_BINARY_DIR}/bin")
find_package(Python3 REQUIRED COMPONENTS Interpreter)
set(EDGEFLY_TIMED_TEST_RUNNER ${PROJECT_SOURCE_DIR}/test/tools/timed_test.py)

function(edgefly_timed_test)
  cmake_parse_arguments(T "" "NAME;TIMEOUT;WORKING_DIRECTORY" "COMMAND;LABELS;ENVIRONMENT" ${ARGN})
  if(NOT T_NAME OR NOT T_COMMAND)
    message(FATAL_ERROR "edgefly_timed_test: NAME and COMMAND are required")
  endif()
  if(T_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "edgefly_timed_test(${T_NAME}): unknown arguments '${T_UNPARSED_ARGUMENTS}'")
  endif()
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  math(EXPR total "2 * ${T_TIMEOUT} + 60")
  set(wd ${PROJECT_SOURCE_DIR})
  if(T_WORKING_DIRECTORY)
    set(wd ${T_WORKING_DIRECTORY})
  endif()
  add_test(NAME ${T_NAME} WORKING_DIRECTORY ${wd}
    COMMAND ${Python3_EXECUTABLE} ${EDGEFLY_TIMED_TEST_RUNNER} --name ${T_NAME}
            --monitor $<TARGET_FILE:edgefly-stall-monitor> --log-dir ${PROJECT_BINARY_DIR}/Testing/stalls
            --summary ${PROJECT_BINARY_DIR}/Testing/edgefly-summary.txt --attempt-timeout ${T_TIMEOUT}
            -- ${T_COMMAND})
  set_tests_properties(${T_NAME} PROPERTIES TIMEOUT ${total} RUN_SERIAL TRUE SKIP_RETURN_CODE 77)
  if(T_LABELS)
    set_tests_properties(${T_NAME} PROPERTIES LABELS "${T_LABELS}")
  endif()
  if(T_ENVIRONMENT)
    set_tests_properties(${T_NAME} PROPERTIES ENVIRONMENT "${T_ENVIRONMENT}")
  endif()
endfunction()
