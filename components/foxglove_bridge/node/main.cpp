// edgefly-foxglove-bridge: one vehicle's topics, live, in Foxglove (see bridge_node.hpp).
#include "bridge_node.hpp"

int main(int argc, char** argv) {
  edgefly::foxglove::BridgeConfig config;
  return edgefly::app::run(
      argc, argv,
      {"edgefly-foxglove-bridge", "Streams a vehicle's topics to Foxglove over its WebSocket protocol (cdr, ros2msg)",
       "foxglove_bridge"},
      [&](edgefly::params::Table& t, CLI::App&) { config.bind(t); },
      [&](edgefly::app::Context& ctx) {
        edgefly::foxglove::BridgeNode node(ctx, config);
        node.run();
      });
}
