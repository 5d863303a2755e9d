// edgefly-command-relay: the robot-side relay (see relay_node.hpp).
#include "relay_node.hpp"

int main(int argc, char** argv) {
  edgefly::relay::NodeConfig config;
  return edgefly::app::run(
      argc, argv,
      {"edgefly-command-relay", "Robot-side relay: plays the edge MPC's plan on the robot clock, with failsafe",
       "command_relay"},
      [&](edgefly::params::Table& t, CLI::App&) { config.bind(t); },
      [&](edgefly::app::Context& ctx) {
        edgefly::relay::RelayNode node(ctx, config);
        node.run();
      });
}
