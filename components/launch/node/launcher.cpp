// Command line -> launch: variables, file, order, plan, then dry-run text or a supervised run.
#include "edgefly/launch/launcher.hpp"

#include <unistd.h>

#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "edgefly/launch/exec_plan.hpp"
#include "edgefly/launch/expand.hpp"
#include "edgefly/launch/launch_file.hpp"
#include "edgefly/launch/start_order.hpp"
#include "edgefly/launch/supervisor.hpp"

namespace edgefly::launch {

namespace {

std::string timestamp_run_name() {
  const std::time_t now = std::time(nullptr);
  std::tm local{};
  ::localtime_r(&now, &local);
  char text[32];
  std::strftime(text, sizeof text, "%Y%m%d-%H%M%S", &local);
  return text;
}

bool want_colour(const std::string& mode) {
  if (mode == "always") return true;
  if (mode == "never") return false;
  const char* term = std::getenv("TERM");
  return ::isatty(1) == 1 && std::getenv("NO_COLOR") == nullptr && !(term != nullptr && std::string(term) == "dumb");
}

}  // namespace

int run_launcher(const LauncherConfig& config) {
  Variables vars(Variables::from_environ());
  for (const auto& assignment : config.vars) {
    try {
      const auto [key, value] = parse_assignment(assignment);
      vars.set(key, value);
    } catch (const std::invalid_argument& e) {
      std::cerr << "edgefly-launch: --var " << e.what() << "\n";
      return kExitUsage;
    }
  }
  vars.set_default("RUN_NAME", timestamp_run_name());  // a fresh run dir per run unless told otherwise

  LaunchSpec spec;
  std::vector<std::size_t> order;
  try {
    spec = load_launch_file(config.file, vars);
    order = start_order(spec.processes);
  } catch (const std::exception& e) {
    std::cerr << "edgefly-launch: " << e.what() << "\n";
    return kExitUsage;
  }
  if (config.duration_s) spec.duration_s = config.duration_s;

  PlanOptions plan_options;
  plan_options.bin_dirs = config.bin_dirs;
  plan_options.base_env = vars.environment();
  const Plans plans = make_plans(spec, plan_options);

  if (config.dry_run) {
    std::cout << describe_plans(spec, plans, order) << std::flush;
    return plans.problems.empty() ? kExitOk : kExitUsage;
  }
  if (!plans.problems.empty()) {
    std::cerr << "edgefly-launch: " << config.file << ": cannot start the run:\n";
    for (const auto& p : plans.problems) std::cerr << "  - " << p << "\n";
    return kExitUsage;
  }
  // The plan next to the logs records what this run actually executed.
  std::error_code ec;
  std::filesystem::create_directories(spec.run_dir, ec);
  std::ofstream(std::filesystem::path(spec.run_dir) / "launch.plan.txt") << describe_plans(spec, plans, order);

  RunOptions options;
  options.colour = want_colour(config.colour);
  return run_launch(spec, plans.plans, order, options);
}

}  // namespace edgefly::launch
