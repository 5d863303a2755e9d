# The relay's per-cycle path at the message boundary (command in; attitude, status, timing out),
# shared with the fleet simulator; generated message types, no DDS entities.
edgefly_library(relay_cycle INCLUDE include SOURCES relay_cycle.cpp PUBLIC edgefly::convert edgefly::relay_core)

add_executable(edgefly-command-relay main.cpp relay_node.cpp)
target_link_libraries(edgefly-command-relay PRIVATE edgefly::common edgefly::relay_core edgefly::relay_cycle edgefly_warnings)
set_target_properties(edgefly-command-relay PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
install(TARGETS edgefly-command-relay RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
