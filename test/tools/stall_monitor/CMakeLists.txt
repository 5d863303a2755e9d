add_executable(edgefly-stall-monitor main.cpp)
target_link_libraries(edgefly-stall-monitor PRIVATE CLI11::CLI11 nlohmann_json::nlohmann_json Threads::Threads edgefly_warnings)
set_target_properties(edgefly-stall-monitor PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
