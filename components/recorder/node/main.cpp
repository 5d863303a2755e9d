// edgefly-recorder: records one vehicle's topics into a run folder (see recorder_node.hpp).
#include "recorder_node.hpp"

int main(int argc, char** argv) {
  edgefly::recorder::RecorderConfig config;
  return edgefly::app::run(
      argc, argv,
      {"edgefly-recorder", "Records every topic of a vehicle into CSV files and summary.json", "recorder"},
      [&](edgefly::params::Table& t, CLI::App&) { config.bind(t); },
      [&](edgefly::app::Context& ctx) {
        edgefly::recorder::RecorderNode node(ctx, config);
        node.run();
      });
}
