# edgefly-mpc-bench: closed-loop solve-time and accuracy benchmark of the MPC backends (not a test).
add_executable(edgefly-mpc-bench mpc_bench.cpp)
# edgefly::recorder_core: the statistics every edgefly table uses (NaN, not 0, over no sample).
target_link_libraries(edgefly-mpc-bench PRIVATE edgefly::mpc_core edgefly::recorder_core nlohmann_json::nlohmann_json
  CLI11::CLI11 edgefly_warnings)
install(TARGETS edgefly-mpc-bench RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
