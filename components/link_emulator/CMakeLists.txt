# Link emulator: the link model (core/, no DDS) and the two-domain forwarding node (node/).
add_library(edgefly_link_core STATIC core/src/link_model.cpp)
add_library(edgefly::link_core ALIAS edgefly_link_core)
target_include_directories(edgefly_link_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/core/include>)
target_link_libraries(edgefly_link_core PUBLIC edgefly::types edgefly::params PRIVATE edgefly_warnings)

add_executable(edgefly-link-emulator node/main.cpp node/link_emulator_node.cpp)
# edgefly::stats: the summary statistics every edgefly table uses.
target_link_libraries(edgefly-link-emulator PRIVATE edgefly::common edgefly::link_core edgefly::stats
                      nlohmann_json::nlohmann_json edgefly_warnings)
set_target_properties(edgefly-link-emulator PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
install(TARGETS edgefly-link-emulator RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
