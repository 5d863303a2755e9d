add_executable(edgefly-mpc main.cpp mpc_node.cpp)
target_link_libraries(edgefly-mpc PRIVATE edgefly::common edgefly::mpc_core edgefly_warnings)
set_target_properties(edgefly-mpc PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
install(TARGETS edgefly-mpc RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
