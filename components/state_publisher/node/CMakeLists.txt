add_executable(edgefly-state-publisher main.cpp vehicle_node.cpp)
target_link_libraries(edgefly-state-publisher PRIVATE edgefly::common edgefly::vehicle_core edgefly_warnings)
set_target_properties(edgefly-state-publisher PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
install(TARGETS edgefly-state-publisher RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
