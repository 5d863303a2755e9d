// edgefly-mpc-fleet: the MPCs of N vehicles in one edge process (see mpc_fleet_node.hpp).
#include "mpc_fleet_node.hpp"
#include "vehicles_flag.hpp"

#include <CLI/CLI.hpp>

int main(int argc, char** argv) {
  edgefly::fleet::MpcFleetConfig config;
  auto args = edgefly::fleet::rewrite_vehicles_flag(argc, argv);
  auto av = edgefly::fleet::as_argv(args);
  return edgefly::app::run(
      static_cast<int>(args.size()), av.data(),
      {"edgefly-mpc-fleet", "The nonlinear MPCs of N vehicles in one edge process, over Fast DDS", "mpc_fleet", true},
      [&](edgefly::params::Table& t, CLI::App& cli) {
        config.bind(t);
        // Shown by --help; the value itself arrives as --set fleet.vehicles=N (vehicles_flag.hpp).
        cli.add_option("--vehicles", config.fleet.vehicles, "vehicles to serve (config: fleet.vehicles)");
      },
      [&](edgefly::app::Context& ctx) {
        edgefly::fleet::MpcFleetNode fleet(ctx, config);
        fleet.run();
      });
}
