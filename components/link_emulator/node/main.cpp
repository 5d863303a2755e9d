// edgefly-link-emulator: emulated WiFi between the robot's and the edge's DDS domains (see
// link_emulator_node.hpp).
#include "link_emulator_node.hpp"

int main(int argc, char** argv) {
  edgefly::link_emulator::NodeConfig config;
  return edgefly::app::run(
      argc, argv,
      {"edgefly-link-emulator", "Emulated WiFi between the robot's and the edge's DDS domains", "link_emulator"},
      [&](edgefly::params::Table& t, CLI::App&) { config.bind(t); },
      [&](edgefly::app::Context& ctx) {
        edgefly::link_emulator::LinkEmulatorNode node(ctx, config);
        node.run();
      });
}
