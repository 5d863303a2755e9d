// edgefly-mpc: the paper's NMPC as an edge service (see mpc_node.hpp), or one solve with --solve-once.
#include "mpc_node.hpp"

#include "edgefly/mpc/solve_once.hpp"

#include <CLI/CLI.hpp>

#include <fstream>
#include <iostream>
#include <sstream>

int main(int argc, char** argv) {
  edgefly::mpc::NodeConfig config;
  std::string solve_once;
  return edgefly::app::run(
      argc, argv, {"edgefly-mpc", "Nonlinear MPC for a multirotor, run on the edge over Fast DDS", "mpc"},
      [&](edgefly::params::Table& t, CLI::App& cli) {
        config.bind(t);
        cli.add_option("--solve-once", solve_once,
                       "read one problem (JSON: state, reference, params) from FILE, print the first input and cost as JSON, exit");
      },
      [&](edgefly::app::Context& ctx) {
        if (!solve_once.empty()) {
          std::ifstream in(solve_once);
          if (!in) throw std::runtime_error("--solve-once: cannot read " + solve_once);
          std::stringstream ss;
          ss << in.rdbuf();
          std::cout << edgefly::mpc::solve_once_json(ss.str()) << std::endl;
          return;
        }
        edgefly::mpc::MpcNode node(ctx, config);
        node.run();
      });
}
