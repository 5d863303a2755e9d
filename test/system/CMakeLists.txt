# System tests: network namespaces, docker compose, helm render + smoke. The timed ones (flights)
# run beside the host-stall monitor: edgefly_timed_test (test/cmake/EdgeflyTimedTest.cmake).
edgefly_timed_test(NAME system.netns_loop COMMAND bash ${PROJECT_SOURCE_DIR}/test/system/netns_loop.sh
  LABELS system TIMEOUT 200 ENVIRONMENT "EDGEFLY_BIN=${PROJECT_BINARY_DIR}/bin")

# Two hosts, two clocks (issue 16): the netns loop with the robot side's wall clock shifted by the
# LD_PRELOAD shim (test/tools/clock_shim), +5 s and -1 h at 200 ppm, each beside an unshifted
# reference flown back to back; plus5 also flies the negative half (MPC told the clocks are synchronized).
foreach(c IN ITEMS plus5 minus1h_drift)
  edgefly_timed_test(NAME system.clock_offset.${c} COMMAND bash ${PROJECT_SOURCE_DIR}/test/system/clock_offset.sh ${c}
    LABELS system TIMEOUT 300 ENVIRONMENT "EDGEFLY_BIN=${PROJECT_BINARY_DIR}/bin;EDGEFLY_LIB=${PROJECT_BINARY_DIR}/lib")
endforeach()

# 20 s of the realistic profile over its emulated WiFi: bounded tracking (from the tolerance sweep) and
# a complete timing chain.
edgefly_timed_test(NAME system.realistic_wifi COMMAND bash ${PROJECT_SOURCE_DIR}/test/system/realistic_wifi.sh
  LABELS system TIMEOUT 200 ENVIRONMENT "EDGEFLY_BIN=${PROJECT_BINARY_DIR}/bin")

add_test(NAME system.helm.lint   COMMAND bash ${PROJECT_SOURCE_DIR}/test/system/helm/lint.sh)
add_test(NAME system.helm.schema COMMAND bash ${PROJECT_SOURCE_DIR}/test/system/helm/schema.sh)
add_test(NAME system.helm.render COMMAND bash ${PROJECT_SOURCE_DIR}/test/system/helm/render.sh)
set_tests_properties(system.helm.lint system.helm.schema system.helm.render PROPERTIES LABELS system TIMEOUT 300)
# The chart against the Kubernetes API's own schemas, the validator's unit checks, the Grafana
# dashboard against the metrics in the C++ sources, the helm test's judge (no cluster, no DDS).
foreach(t IN ITEMS api_schemas k8s_validator dashboard test_loop)
  add_test(NAME system.helm.${t} COMMAND bash ${PROJECT_SOURCE_DIR}/test/system/helm/${t}.sh)
  set_tests_properties(system.helm.${t} PROPERTIES LABELS system TIMEOUT 600 SKIP_RETURN_CODE 77)
endforeach()
add_subdirectory(security)
add_subdirectory(fleet)

# docker compose system tests (containers/, docs/deploy-docker.md). The first one builds the image
# (containers/build-images: offline base when needed; cached afterwards), hence the timeout (per
# attempt; a STALL flies it once more, with the image then cached).
foreach(t IN ITEMS compose_loop compose_restart compose_fleet)
  edgefly_timed_test(NAME system.docker.${t} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/docker/${t}.sh
    LABELS system TIMEOUT 4200)
endforeach()
# The same crash with the hot-standby replica running (compose profile standby).
edgefly_timed_test(NAME system.docker.compose_standby COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/docker/compose_restart.sh
  LABELS system TIMEOUT 4200 ENVIRONMENT "EDGEFLY_RESTART_STANDBY=1")
# The fault-injection suite (docs/resilience.md); the fuzz run is registered from test/fuzz.
add_subdirectory(resilience)

# The chart's rendered pod specs started as containers under Docker (after the docker tests built
# the image; smoke.sh builds it itself if it is missing).
edgefly_timed_test(NAME system.helm.smoke COMMAND bash ${PROJECT_SOURCE_DIR}/test/system/helm/smoke.sh
  LABELS system TIMEOUT 3900)
