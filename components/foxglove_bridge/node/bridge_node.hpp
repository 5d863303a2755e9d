// edgefly-foxglove-bridge: a live view of one vehicle in Foxglove. Reads every vehicle topic raw
// (the serialized CDR as the publisher sent it, through the same table and schemas as the
// recorder's flight.mcap) and serves it over the Foxglove WebSocket protocol v1 (websocketpp on
// standalone asio). Channels: topic "/uav1/odometry", encoding cdr, schema ros2msg. Binds
// 127.0.0.1 by default; ws.address=0.0.0.0 exposes it (no authentication: docs/foxglove.md).
// Each client has a bounded queue: a slow client loses its oldest messages (counted), and one that
// reads nothing for client.stall_timeout_s is disconnected; the DDS callbacks never wait on a client.
#pragma once

#include "edgefly/common/app.hpp"
#include "edgefly/foxglove_bridge/session.hpp"

#include <memory>
#include <string>

namespace edgefly::foxglove {

struct BridgeConfig {
  std::string address = "127.0.0.1";  // ws.address: the WebSocket's listening address
  int port = 8765;                     // ws.port: Foxglove's default for a WebSocket connection
  std::string topics;                  // comma-separated vehicle topics to offer; empty = all
  int max_queued_messages = 1000;      // client.max_queued_messages
  int max_queued_kib = 8192;           // client.max_queued_kib
  double stall_timeout_s = 5.0;        // client.stall_timeout_s
  int reader_depth = 10;               // dds.reader_depth: keep-last depth of the best-effort readers
  void bind(params::Table& t);
};

class BridgeNode {
 public:
  /// Starts the DDS readers and the WebSocket server. Throws std::runtime_error naming the address
  /// and port if it cannot listen.
  BridgeNode(app::Context& ctx, const BridgeConfig& config);
  ~BridgeNode();
  /// Serves until shutdown.
  void run();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace edgefly::foxglove
