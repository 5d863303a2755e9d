# Recorder: summary figures and CPU sampling core (no DDS), and the node (node/) writing run folders.
add_library(edgefly_recorder_core STATIC core/src/summary.cpp core/src/cpu.cpp)
add_library(edgefly::recorder_core ALIAS edgefly_recorder_core)
target_include_directories(edgefly_recorder_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/core/include>)
target_link_libraries(edgefly_recorder_core PUBLIC edgefly::types edgefly::stats PRIVATE edgefly_warnings)

add_executable(edgefly-recorder node/main.cpp node/recorder_node.cpp node/mcap_recording.cpp)
target_link_libraries(edgefly-recorder PRIVATE edgefly::common edgefly::recorder_core edgefly::mcap nlohmann_json::nlohmann_json
  yaml-cpp edgefly_warnings)
set_target_properties(edgefly-recorder PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
install(TARGETS edgefly-recorder RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
