// The launch description after parsing and variable expansion: what edgefly-launch starts, in
// which order, how it knows each process is ready, and what a process exit means for the run.
// Plain std types only, so the core (parse, order, policy) is unit-tested without processes.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace edgefly::launch {

/// How the launcher decides that a started process is ready (its dependents may start).
struct ReadyCheck {
  enum class Kind { kStarted, kLogContains, kHttp, kDelay };
  Kind kind = Kind::kStarted;  // kStarted: ready as soon as it is spawned
  std::string text;            // kLogContains: substring of one output line; kHttp: http://host:port/path
  double delay_s = 0.0;        // kDelay: ready this long after spawn
};

/// What a process exit means: a service must run until the launcher stops it; a primary ends the
/// run successfully when it exits 0 (e.g. a recorder with a bounded duration).
enum class Role { kService, kPrimary };

enum class RestartPolicy { kNever, kOnFailure };

struct ProcessSpec {
  std::string name;                          // unique; also the log file name (logs/<name>.log)
  std::vector<std::string> command;          // argv; command[0] is looked up on PATH unless it has a '/'
  std::vector<std::string> after;            // names that must be ready before this one starts
  std::map<std::string, std::string> env;    // added on top of the launch-wide env
  std::string netns;                         // non-empty: run through `ip netns exec <netns>`
  std::string cwd;                           // empty: the launcher's working directory
  Role role = Role::kService;
  ReadyCheck ready;
  double ready_timeout_s = 10.0;             // the check must pass within this, after spawn
  double stop_timeout_s = 5.0;               // after the stop signal, SIGKILL once this elapses
  int stop_signal = 2;                       // SIGINT (2) or SIGTERM (15)
  RestartPolicy restart = RestartPolicy::kNever;
  int max_restarts = 3;                      // with kOnFailure: restarts allowed over the whole run
  double restart_delay_s = 1.0;              // wait before a restart, so a crash loop does not spin
};

struct LaunchSpec {
  std::string source;                        // file the spec came from (for messages)
  std::string run_dir;                       // logs go to <run_dir>/logs/<name>.log
  std::map<std::string, std::string> env;    // added to every process
  std::optional<double> duration_s;          // end the run this long after every process is ready
  std::vector<ProcessSpec> processes;        // in file order
};

}  // namespace edgefly::launch
