// edgefly-reference-generator: publishes the reference trajectory (see reference_node.hpp).
#include "reference_node.hpp"

int main(int argc, char** argv) {
  edgefly::reference::NodeConfig config;
  return edgefly::app::run(
      argc, argv,
      {"edgefly-reference-generator", "Publishes the reference trajectory (circle, helix, ...) as a preview",
       "reference_generator"},
      [&](edgefly::params::Table& t, CLI::App&) { config.bind(t); },
      [&](edgefly::app::Context& ctx) {
        edgefly::reference::ReferenceNode node(ctx, config);
        node.run();
      });
}
