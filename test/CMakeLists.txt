# ctest labels: unit (core libraries, no DDS), integration (processes over real DDS on loopback),
# system (network namespaces, docker compose, helm render).
include(GoogleTest)
# edgefly_timed_test(): every timed integration and system test runs beside the host-stall monitor.
include(${CMAKE_CURRENT_SOURCE_DIR}/cmake/EdgeflyTimedTest.cmake)
add_subdirectory(tools/stall_monitor)
add_subdirectory(tools/fake_mpc)
add_subdirectory(tools/udp_pingpong)
add_subdirectory(tools/dds_pingpong)
add_subdirectory(tools/rogue)
add_subdirectory(tools/clock_shim)
foreach(dir IN ITEMS unit integration system fuzz sanitize)
  add_subdirectory(${dir})
endforeach()

# The rule that tells a host stall from a fault (test/tools/stalls.py) and check_run.py's verdicts,
# on fake monitor files and run folders, and scripts/report's split lines: plain Python, no processes.
add_test(NAME unit.tools.stalls COMMAND ${Python3_EXECUTABLE} -m unittest -v test_stalls test_check_run test_verdicts test_report
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/tools/tests)
set_tests_properties(unit.tools.stalls PROPERTIES LABELS unit TIMEOUT 120)
