# Fleet system test: four vehicles at once through scripts/fleet-launch (fleet sim + MPC fleet).
edgefly_timed_test(NAME system.fleet.four_vehicles COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/four_vehicles.sh
  LABELS system TIMEOUT 150 ENVIRONMENT "EDGEFLY_BIN=${PROJECT_BINARY_DIR}/bin")
