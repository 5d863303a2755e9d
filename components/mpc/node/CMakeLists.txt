# The per-vehicle MPC cycle at the message boundary (gate -> controller -> command/diagnostics),
# shared by edgefly-mpc and the fleet's edgefly-mpc-fleet; generated message types, no DDS entities.
edgefly_library(mpc_cycle INCLUDE include SOURCES mpc_cycle.cpp PUBLIC edgefly::common edgefly::mpc_core)

add_executable(edgefly-mpc main.cpp mpc_node.cpp)
target_link_libraries(edgefly-mpc PRIVATE edgefly::common edgefly::mpc_core edgefly::mpc_cycle edgefly_warnings)
set_target_properties(edgefly-mpc PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
install(TARGETS edgefly-mpc RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
