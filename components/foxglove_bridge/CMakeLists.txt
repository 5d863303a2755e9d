# foxglove_bridge: a live view of a vehicle in Foxglove. The core (protocol messages, a client's
# subscriptions and bounded send queue) is plain C++ with nlohmann-json; the node adds the DDS raw
# readers and the WebSocket server (websocketpp on standalone asio, as Debian packages them).
add_library(edgefly_foxglove_core STATIC core/src/protocol.cpp core/src/session.cpp)
add_library(edgefly::foxglove_core ALIAS edgefly_foxglove_core)
target_include_directories(edgefly_foxglove_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/core/include>)
target_link_libraries(edgefly_foxglove_core PRIVATE nlohmann_json::nlohmann_json edgefly_warnings)

if(TARGET edgefly::common)
  # websocketpp's CMake config names its include folder only; asio is header-only (standalone).
  add_library(edgefly_websocketpp INTERFACE)
  target_include_directories(edgefly_websocketpp SYSTEM INTERFACE ${WEBSOCKETPP_INCLUDE_DIR} ${ASIO_INCLUDE_DIR})
  target_compile_definitions(edgefly_websocketpp INTERFACE ASIO_STANDALONE _WEBSOCKETPP_CPP11_STL_)
  add_executable(edgefly-foxglove-bridge node/main.cpp node/bridge_node.cpp)
  target_link_libraries(edgefly-foxglove-bridge PRIVATE edgefly::common edgefly::foxglove_core edgefly_websocketpp
    Threads::Threads edgefly_warnings)
  set_target_properties(edgefly-foxglove-bridge PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
  install(TARGETS edgefly-foxglove-bridge RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
