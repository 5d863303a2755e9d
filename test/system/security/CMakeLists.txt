# DDS Security tests (docs/security.md): the attacker tool and the tests that use it.
# Added from test/system/CMakeLists.txt with add_subdirectory(security).
add_executable(edgefly-sec-rogue ${CMAKE_CURRENT_LIST_DIR}/rogue_main.cpp)
target_link_libraries(edgefly-sec-rogue PRIVATE edgefly::common edgefly_warnings)
set_target_properties(edgefly-sec-rogue PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

add_test(NAME system.security.startup_checks COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/startup_checks.sh)
# Exit 77 (SKIP_RETURN_CODE) when a case cannot run here, with the reason: never a pass.
set_tests_properties(system.security.startup_checks PROPERTIES LABELS "system;security" TIMEOUT 120
  SKIP_RETURN_CODE 77 ENVIRONMENT "EDGEFLY_BIN=${PROJECT_BINARY_DIR}/bin")
# The flights: one loop at a time on a 2-core host (RUN_SERIAL); capture needs tcpdump (root or
# CAP_NET_RAW), else it exits 77.
foreach(mode IN ITEMS circle intruders capture overhead)
  add_test(NAME system.security.${mode} COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/secure_loop.sh ${mode})
  set_tests_properties(system.security.${mode} PROPERTIES LABELS "system;security" TIMEOUT 300 RUN_SERIAL TRUE
    SKIP_RETURN_CODE 77 ENVIRONMENT "EDGEFLY_BIN=${PROJECT_BINARY_DIR}/bin")
endforeach()
# The overhead test is a regression guard (security must not triple the loop's RTT): a timing ratio
# on a shared 2-core host is too noisy to gate CI on the 2x target, which scripts/bench-security
# judges over more and longer pairs (docs/security.md).
set_tests_properties(system.security.overhead PROPERTIES
  ENVIRONMENT "EDGEFLY_BIN=${PROJECT_BINARY_DIR}/bin;SEC_PAIRS=3;SEC_DURATION=15;SEC_RATIO_MAX=3.0")

# Secure discovery under load (discovery_stress_main.cpp): N secure participants authenticating with
# each other at once, R rounds; every reader must match every writer (the Fast DDS 2.9.1 race the
# auth guard serializes left one participant pair unmatched for good). Not timed: a round has 15 s.
add_executable(edgefly-sec-discovery-stress ${CMAKE_CURRENT_LIST_DIR}/discovery_stress_main.cpp)
target_link_libraries(edgefly-sec-discovery-stress PRIVATE edgefly::common edgefly_warnings)
set_target_properties(edgefly-sec-discovery-stress PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
add_test(NAME system.security.discovery_stress COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/discovery_stress.sh)
set_tests_properties(system.security.discovery_stress PROPERTIES LABELS "system;security" TIMEOUT 400 RUN_SERIAL TRUE
  ENVIRONMENT "EDGEFLY_BIN=${PROJECT_BINARY_DIR}/bin")
