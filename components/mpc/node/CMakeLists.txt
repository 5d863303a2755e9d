# The MPC's core -> IDL conversion, shared with the fleet's edgefly-mpc-fleet.
add_library(edgefly_mpc_convert STATIC convert.cpp)
add_library(edgefly::mpc_convert ALIAS edgefly_mpc_convert)
target_include_directories(edgefly_mpc_convert PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(edgefly_mpc_convert PUBLIC edgefly::common edgefly::mpc_core PRIVATE edgefly_warnings)

add_executable(edgefly-mpc main.cpp mpc_node.cpp)
target_link_libraries(edgefly-mpc PRIVATE edgefly::common edgefly::mpc_core edgefly::mpc_convert edgefly_warnings)
set_target_properties(edgefly-mpc PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
install(TARGETS edgefly-mpc RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
