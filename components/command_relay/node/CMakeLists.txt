# The relay's IDL <-> core conversion, shared with the fleet simulator.
add_library(edgefly_relay_convert STATIC convert.cpp)
add_library(edgefly::relay_convert ALIAS edgefly_relay_convert)
target_include_directories(edgefly_relay_convert PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(edgefly_relay_convert PUBLIC edgefly::common edgefly::relay_core PRIVATE edgefly_warnings)

add_executable(edgefly-command-relay main.cpp)
target_link_libraries(edgefly-command-relay PRIVATE edgefly::common edgefly::relay_core edgefly::relay_convert edgefly_warnings)
set_target_properties(edgefly-command-relay PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
install(TARGETS edgefly-command-relay RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
