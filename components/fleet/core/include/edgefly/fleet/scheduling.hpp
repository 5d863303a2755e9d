// CPU placement and priority of the fleet's threads (Linux): parse "0,2-3" CPU lists, pin the
// calling thread or the whole process, and set SCHED_FIFO/RR priority or a nice value where the
// process is permitted to. Failures are returned as text (the caller logs once and carries on
// unpinned), never thrown: a fleet keeps flying without real-time privileges.
#pragma once

#include <string>
#include <vector>

namespace edgefly::params {
class Table;
}

namespace edgefly::fleet {

/// Keys under "sched." (prefix given to bind).
struct SchedParams {
  std::string process_cpus;    // affinity of the whole process, set before DDS starts (its threads inherit it); "" = any
  std::string worker_cpus;     // worker k runs on the (k mod n)-th CPU of this list; "" = not pinned
  std::string policy = "other";  // other | fifo | rr (real-time needs CAP_SYS_NICE or an rtprio limit)
  int priority = 0;            // 1..99 with fifo/rr
  int nice = 0;                // -20..19 with policy other (negative needs CAP_SYS_NICE)
  std::string scope = "workers";  // workers: the solver/sim threads only; process: also set before DDS starts, so
                                  // Fast DDS's receive/event threads inherit it (they deliver the loop's samples)
};

void bind(params::Table& table, SchedParams& p);

/// "0,2-3" -> {0, 2, 3}; "" -> {}. Throws std::invalid_argument naming the text when malformed.
std::vector<int> parse_cpu_list(const std::string& text);

/// Pins the calling thread to `cpus` (empty = no-op). Returns "" or why it failed.
std::string pin_current_thread(const std::vector<int>& cpus);
/// Sets the affinity of every thread the process will create from now on (and the caller's).
std::string pin_process(const std::vector<int>& cpus);
/// Applies policy/priority (fifo, rr) or nice (other) to the calling thread. "" or why it failed.
std::string apply_priority(const SchedParams& p);

/// The start-up placement of a fleet process, called before DDS starts (its threads inherit it):
/// sched.process_cpus, and with sched.scope process the policy/priority. Returns one line per
/// setting that could not be applied (the caller logs them and runs unpinned / at normal priority).
std::vector<std::string> place_process(const SchedParams& p);

/// The placement of a solver or simulation thread (the calling thread): pinned to `cpus` (empty:
/// not pinned), and sched.policy/priority/nice. Warnings as for place_process.
std::vector<std::string> place_thread(const SchedParams& p, const std::vector<int>& cpus);

/// The CPU the calling thread last ran on (-1 if unknown).
int current_cpu();
/// [s] CPU time consumed by the calling thread so far.
double thread_cpu_s();
/// [s] user and system CPU time of the whole process so far.
void process_cpu_s(double* user_s, double* system_s);

}  // namespace edgefly::fleet
