add_executable(edgefly-udp-pingpong main.cpp)
target_link_libraries(edgefly-udp-pingpong PRIVATE edgefly::stats nlohmann_json::nlohmann_json CLI11::CLI11 edgefly_warnings)
set_target_properties(edgefly-udp-pingpong PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
