// edgefly-state-publisher: the simulated vehicle (see vehicle_node.hpp).
#include "vehicle_node.hpp"

int main(int argc, char** argv) {
  edgefly::vehicle::NodeConfig config;
  return edgefly::app::run(
      argc, argv,
      {"edgefly-state-publisher", "Simulated multirotor (URDF) publishing odometry, flying attitude-thrust commands",
       "state_publisher"},
      [&](edgefly::params::Table& t, CLI::App&) { config.bind(t); },
      [&](edgefly::app::Context& ctx) {
        edgefly::vehicle::VehicleNode node(ctx, config);
        node.run();
      });
}
