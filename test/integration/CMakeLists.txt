# Integration tests: separate processes exchanging data over real Fast DDS on loopback.
add_library(edgefly_test_support STATIC ${PROJECT_SOURCE_DIR}/test/support/process.cpp)
target_include_directories(edgefly_test_support PUBLIC ${PROJECT_SOURCE_DIR}/test/support)
target_link_libraries(edgefly_test_support PRIVATE edgefly_warnings)

add_executable(edgefly-msg-echo msg_echo_main.cpp)
target_link_libraries(edgefly-msg-echo PRIVATE edgefly::common edgefly_warnings)

add_executable(edgefly_roundtrip_test roundtrip_test.cpp)
target_link_libraries(edgefly_roundtrip_test PRIVATE edgefly::common edgefly_test_support GTest::gtest_main edgefly_warnings)
target_include_directories(edgefly_roundtrip_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(edgefly_roundtrip_test PRIVATE EDGEFLY_MSG_ECHO_BIN="$<TARGET_FILE:edgefly-msg-echo>")
add_dependencies(edgefly_roundtrip_test edgefly-msg-echo)
gtest_discover_tests(edgefly_roundtrip_test PROPERTIES SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]" LABELS integration TIMEOUT 120 DISCOVERY_TIMEOUT 30)

# The closed loop through the launcher (real processes, real DDS, discovery server on loopback),
# beside the host-stall monitor (test/cmake/EdgeflyTimedTest.cmake).
foreach(mode IN ITEMS circle failsafe robot)
  edgefly_timed_test(NAME integration.closed_loop.${mode}
    COMMAND bash ${PROJECT_SOURCE_DIR}/test/integration/closed_loop.sh ${mode}
    LABELS integration TIMEOUT 200 ENVIRONMENT "EDGEFLY_BIN=${PROJECT_BINARY_DIR}/bin")
endforeach()
add_subdirectory(identify)
# edgefly-launch run on small sh launch files (no DDS).
add_subdirectory(launch)

# A fatal signal is reported with its stack in the component's log (components/common/src/app.cpp).
add_test(NAME integration.crash_report COMMAND bash ${PROJECT_SOURCE_DIR}/test/integration/crash_report.sh)
set_tests_properties(integration.crash_report PROPERTIES LABELS integration TIMEOUT 60
  ENVIRONMENT "EDGEFLY_BIN=${PROJECT_BINARY_DIR}/bin")

# The tolerance sweep's ablation modes are what they say (edge uncompensated, edge compensated, onboard).
add_test(NAME integration.ablation COMMAND bash ${PROJECT_SOURCE_DIR}/test/integration/ablation.sh)
set_tests_properties(integration.ablation PROPERTIES LABELS integration TIMEOUT 240 RUN_SERIAL TRUE
  ENVIRONMENT "EDGEFLY_BIN=${PROJECT_BINARY_DIR}/bin")
# The ecosystem's own readers on a real flight: flight.mcap through @mcap/core + @foxglove/rosmsg2-
# serialization, and the live bridge through @foxglove/ws-protocol (test/ecosystem, npm ci).
foreach(check IN ITEMS mcap foxglove)
  add_test(NAME integration.ecosystem.${check} COMMAND bash ${PROJECT_SOURCE_DIR}/test/ecosystem/${check}_flight.sh)
  set_tests_properties(integration.ecosystem.${check} PROPERTIES LABELS integration TIMEOUT 240 RUN_SERIAL TRUE
    SKIP_RETURN_CODE 77 ENVIRONMENT "EDGEFLY_BIN=${PROJECT_BINARY_DIR}/bin")
endforeach()
# One safety check, both MPCs: the same rogue odometry over DDS to a running edgefly-mpc and
# edgefly-mpc-fleet, refused by reason in each one's /metrics, genuine odometry solved by both.
add_executable(edgefly_rogue_odometry_test rogue_odometry_test.cpp)
target_link_libraries(edgefly_rogue_odometry_test PRIVATE edgefly::common edgefly_test_support PkgConfig::httplib
  GTest::gtest_main edgefly_warnings)
if(TARGET edgefly-mpc-fleet)
  add_dependencies(edgefly_rogue_odometry_test edgefly-mpc edgefly-mpc-fleet)
endif()
gtest_discover_tests(edgefly_rogue_odometry_test PROPERTIES SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]" LABELS integration TIMEOUT 120 RUN_SERIAL TRUE
  ENVIRONMENT "PATH=${PROJECT_BINARY_DIR}/bin:$ENV{PATH}" DISCOVERY_TIMEOUT 30)
