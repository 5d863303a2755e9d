# Fleet system test: four vehicles at once through scripts/fleet-launch (fleet sim + MPC fleet).
add_test(NAME system.fleet.four_vehicles COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/four_vehicles.sh)
set_tests_properties(system.fleet.four_vehicles PROPERTIES LABELS system TIMEOUT 150 RUN_SERIAL TRUE
  ENVIRONMENT "EDGEFLY_BIN=${PROJECT_BINARY_DIR}/bin")
