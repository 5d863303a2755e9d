add_executable(edgefly-command-relay main.cpp)
target_link_libraries(edgefly-command-relay PRIVATE edgefly::common edgefly::relay_core edgefly_warnings)
set_target_properties(edgefly-command-relay PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
install(TARGETS edgefly-command-relay RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
