# edgefly-mpc-bench: closed-loop solve-time and accuracy benchmark of the MPC backends (not a test).
# Its realistic scenarios fly the vehicle simulator core with trajectories of the reference generator
# core, and it reads the shipped MPC config with the identify tool's reader of a node config.
# edgefly::stats: the statistics every edgefly table uses (NaN, not 0, over no sample).
add_executable(edgefly-mpc-bench mpc_bench.cpp)
target_link_libraries(edgefly-mpc-bench PRIVATE edgefly::mpc_core edgefly::vehicle_core edgefly::reference_core
  edgefly::identify_core edgefly::stats nlohmann_json::nlohmann_json CLI11::CLI11 edgefly_warnings)
target_compile_definitions(edgefly-mpc-bench PRIVATE
  EDGEFLY_BENCH_MPC_CONFIG="${PROJECT_SOURCE_DIR}/bringup/uav1/mpc.yaml"
  EDGEFLY_BENCH_URDF="${PROJECT_SOURCE_DIR}/bringup/urdf/firefly.urdf")
install(TARGETS edgefly-mpc-bench RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
