// Turns a LaunchSpec into exactly what will be exec'd: resolved argv (PATH lookup, --bin-dir,
// `ip netns exec` wrapping), the full environment, working directory and log path. The same plan
// is printed by --dry-run and run by the supervisor, so a dry run shows the real thing.
#pragma once

#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "edgefly/launch/launch_spec.hpp"

namespace edgefly::launch {

struct ExecPlan {
  std::string name;
  std::vector<std::string> argv;                 // argv[0] is the resolved program path
  std::vector<std::string> envp;                 // the whole environment, "KEY=VALUE", sorted
  std::map<std::string, std::string> added_env;  // what the launch file and launcher add (shown by --dry-run)
  std::string cwd;                               // empty: inherit the launcher's
  std::string log_path;                          // <run_dir>/logs/<name>.log
};

struct PlanOptions {
  std::vector<std::string> bin_dirs;               // prepended to PATH, first one searched first
  std::map<std::string, std::string> base_env;     // the launcher's environment
};

struct Plans {
  std::vector<ExecPlan> plans;        // same order as spec.processes
  std::vector<std::string> problems;  // e.g. a program not found on PATH; a run must not start if any
};

/// Builds one plan per process. Each child also gets EDGEFLY_RUN_DIR and EDGEFLY_PROCESS_NAME.
Plans make_plans(const LaunchSpec& spec, const PlanOptions& options);

/// Like execvp's lookup: a program with a '/' is taken as a path (relative to `cwd` when given),
/// otherwise the first executable regular file in `path_env` (colon-separated) wins.
std::optional<std::string> find_executable(const std::string& program, const std::string& path_env,
                                           const std::string& cwd = "");

/// Quotes for a POSIX shell only when needed, so printed commands can be pasted back.
std::string shell_quote(const std::string& word);

/// The --dry-run text: run dir, start order and, per process, command, added env, readiness, policy.
std::string describe_plans(const LaunchSpec& spec, const Plans& plans, const std::vector<std::size_t>& order);

}  // namespace edgefly::launch
