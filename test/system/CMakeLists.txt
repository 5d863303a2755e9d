# System tests: network namespaces, docker compose, helm render + smoke.
add_test(NAME system.netns_loop COMMAND bash ${PROJECT_SOURCE_DIR}/test/system/netns_loop.sh)
set_tests_properties(system.netns_loop PROPERTIES LABELS system TIMEOUT 200 RUN_SERIAL TRUE
  ENVIRONMENT "EDGEFLY_BIN=${PROJECT_BINARY_DIR}/bin")

add_test(NAME system.helm.lint   COMMAND bash ${PROJECT_SOURCE_DIR}/test/system/helm/lint.sh)
add_test(NAME system.helm.schema COMMAND bash ${PROJECT_SOURCE_DIR}/test/system/helm/schema.sh)
add_test(NAME system.helm.render COMMAND bash ${PROJECT_SOURCE_DIR}/test/system/helm/render.sh)
set_tests_properties(system.helm.lint system.helm.schema system.helm.render PROPERTIES LABELS system TIMEOUT 300)
add_subdirectory(security)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fleet/CMakeLists.txt)
  add_subdirectory(fleet)
endif()
