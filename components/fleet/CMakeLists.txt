# fleet: many vehicles per process, for one small edge box (and shards of a larger fleet on Kubernetes).
#   edgefly_fleet_core   layout (namespaces, altitudes, phases), deadline accounting, EDF run queue,
#                        thread placement/priority: std/Eigen/POSIX, no DDS (unit-tested)
#   (unit tests: test/unit/fleet)
#   edgefly-mpc-fleet    N vehicles' mpc::MpcCycle (edgefly-mpc's own per-cycle path) in one edge
#                        process, one DDS participant
#   edgefly-fleet-sim    N vehicles (VehicleSim: vehicle core + relay::RelayCycle, edgefly-command-relay's
#                        own per-cycle path, + reference core) in one robot-side process
# The benchmark (bench/fleet_bench.py) and the launch generator (scripts/fleet-launch) drive them.
edgefly_library(fleet_core INCLUDE core/include
  SOURCES core/src/layout.cpp core/src/deadline_monitor.cpp core/src/ready_queue.cpp core/src/scheduling.cpp
  PUBLIC edgefly::types edgefly::params Threads::Threads)

# The executables reuse the other components' cores: only when those are part of this build.
if(TARGET edgefly::common AND TARGET edgefly::mpc_cycle AND TARGET edgefly::relay_cycle AND
   TARGET edgefly::reference_core AND TARGET edgefly::vehicle_core AND TARGET edgefly::recorder_core)
  add_executable(edgefly-mpc-fleet node/mpc_fleet_main.cpp node/mpc_fleet_node.cpp)
  target_link_libraries(edgefly-mpc-fleet PRIVATE edgefly::fleet_core edgefly::common edgefly::mpc_cycle
    edgefly::recorder_core nlohmann_json::nlohmann_json edgefly_warnings)

  # One simulated vehicle without DDS (the fleet simulator's per-vehicle cycle; unit-tested).
  edgefly_library(fleet_vehicle_sim INCLUDE node SOURCES node/vehicle_sim.cpp
    PUBLIC edgefly::fleet_core edgefly::common edgefly::vehicle_core edgefly::relay_cycle edgefly::reference_core
    edgefly::recorder_core)

  add_executable(edgefly-fleet-sim node/fleet_sim_main.cpp node/fleet_sim_node.cpp)
  target_link_libraries(edgefly-fleet-sim PRIVATE edgefly::fleet_vehicle_sim edgefly::recorder_core
    nlohmann_json::nlohmann_json edgefly_warnings)

  set_target_properties(edgefly-mpc-fleet edgefly-fleet-sim PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
  install(TARGETS edgefly-mpc-fleet edgefly-fleet-sim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(FILES config/mpc_fleet.yaml config/fleet_sim.yaml DESTINATION ${CMAKE_INSTALL_DATADIR}/edgefly/fleet)
  install(PROGRAMS bench/fleet_bench.py DESTINATION ${CMAKE_INSTALL_BINDIR} RENAME edgefly-fleet-bench)
endif()
