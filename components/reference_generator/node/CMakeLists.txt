add_executable(edgefly-reference-generator main.cpp reference_node.cpp)
target_link_libraries(edgefly-reference-generator PRIVATE edgefly::common edgefly::reference_core edgefly_warnings)
set_target_properties(edgefly-reference-generator PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
install(TARGETS edgefly-reference-generator RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
