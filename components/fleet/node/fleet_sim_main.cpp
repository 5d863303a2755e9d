// edgefly-fleet-sim: the robot side of N vehicles in one process (see fleet_sim_node.hpp).
#include "fleet_sim_node.hpp"
#include "vehicles_flag.hpp"

#include <CLI/CLI.hpp>

int main(int argc, char** argv) {
  edgefly::fleet::FleetSimConfig config;
  auto args = edgefly::fleet::rewrite_vehicles_flag(argc, argv);
  auto av = edgefly::fleet::as_argv(args);
  return edgefly::app::run(
      static_cast<int>(args.size()), av.data(),
      {"edgefly-fleet-sim", "N simulated vehicles with their relays and references in one robot-side process", "fleet_sim",
       true},
      [&](edgefly::params::Table& t, CLI::App& cli) {
        config.bind(t);
        // Shown by --help; the value itself arrives as --set fleet.vehicles=N (vehicles_flag.hpp).
        cli.add_option("--vehicles", config.fleet.vehicles, "vehicles to simulate (config: fleet.vehicles)");
      },
      [&](edgefly::app::Context& ctx) {
        edgefly::fleet::FleetSimNode sim(ctx, config);
        sim.run();
      });
}
