// edgefly-launch as a function of its command line: load the file, resolve variables, plan, then
// either print the plan (--dry-run) or run it. main() only parses argv into LauncherConfig.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace edgefly::launch {

struct LauncherConfig {
  std::string file;                   // the launch YAML
  std::vector<std::string> vars;      // "KEY=VALUE", from --var; beat the environment
  std::optional<double> duration_s;   // --duration: overrides the file's duration_s
  bool dry_run = false;               // print the resolved commands and env, start nothing
  std::vector<std::string> bin_dirs;  // --bin-dir: prepended to PATH
  std::string colour = "auto";        // auto | always | never
};

/// Returns the process exit code (supervisor.hpp lists them). Messages go to stdout/stderr.
int run_launcher(const LauncherConfig& config);

}  // namespace edgefly::launch
