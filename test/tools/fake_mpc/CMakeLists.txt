add_executable(edgefly-fake-mpc main.cpp)
target_link_libraries(edgefly-fake-mpc PRIVATE edgefly::common edgefly_warnings)
set_target_properties(edgefly-fake-mpc PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
