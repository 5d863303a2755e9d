// Runs a planned launch: fork/exec each process in its own process group, pump its output to the
// console (prefixed) and to its log file, check readiness, decide on exits, and stop everything in
// reverse start order. POSIX/Linux; single-threaded poll() loop (HTTP probes run on std::async).
#pragma once

#include <cstddef>
#include <optional>
#include <vector>

#include "edgefly/launch/exec_plan.hpp"
#include "edgefly/launch/launch_spec.hpp"

namespace edgefly::launch {

// The launcher's exit codes (also in docs/launch.md).
inline constexpr int kExitOk = 0;             // clean stop: signal, --duration, or a primary exited 0
inline constexpr int kExitInternal = 1;       // a bug or an OS error in the launcher itself
inline constexpr int kExitUsage = 2;          // bad command line, bad launch file, program not found
inline constexpr int kExitProcessFailed = 3;  // a process died unexpectedly or could not be exec'd
inline constexpr int kExitReadyTimeout = 4;   // a readiness check did not pass in time

struct RunOptions {
  bool colour = false;                 // ANSI colours on the console
  std::size_t tail_lines = 20;         // lines of a dead process's log shown on failure
  std::optional<double> duration_s;    // overrides spec.duration_s
  int console_fd = 1;                  // where the prefixed view goes
};

/// Runs until the end of the run and returns the exit code. Handles SIGINT, SIGTERM and SIGHUP
/// while it runs (first: clean stop; second: SIGKILL everything now). Plans are indexed like
/// spec.processes; `order` comes from start_order().
int run_launch(const LaunchSpec& spec, const std::vector<ExecPlan>& plans, const std::vector<std::size_t>& order,
               const RunOptions& options);

}  // namespace edgefly::launch
