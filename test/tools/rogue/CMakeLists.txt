# edgefly-rogue: TEST ONLY garbage publisher for the resilience suite (test/system/resilience).
# Added from test/CMakeLists.txt with: add_subdirectory(tools/rogue)
add_executable(edgefly-rogue rogue_main.cpp)
target_link_libraries(edgefly-rogue PRIVATE edgefly::common nlohmann_json::nlohmann_json edgefly_warnings)
set_target_properties(edgefly-rogue PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
