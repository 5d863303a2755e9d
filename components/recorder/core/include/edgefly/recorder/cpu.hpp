// CPU usage like the paper's us/sy figures: per process from /proc/<pid>/stat, for a cgroup from
// cpu.stat (a container's, or the whole edge side's), and host-wide from /proc/stat. Percent of ONE
// core (so 100 % = one core busy; the paper's figures are of the whole 6-core host: divide by cores).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace edgefly::recorder {

struct CpuTimes {
  double user_s = 0.0;
  double system_s = 0.0;
};

/// utime/stime of a process, summed over its threads. nullopt if it is gone.
std::optional<CpuTimes> read_process_cpu(int pid);
/// Resident memory (VmRSS of /proc/<pid>/status) in MiB. nullopt if it is gone.
std::optional<double> read_process_rss_mib(int pid);
/// user/system usec of a cgroup v2 folder (e.g. /sys/fs/cgroup/system.slice/docker-<id>.scope).
std::optional<CpuTimes> read_cgroup_cpu(const std::string& cgroup_dir);
/// Host totals over all cores, from /proc/stat.
std::optional<CpuTimes> read_host_cpu();
/// PIDs whose /proc/<pid>/comm equals name (comm is truncated to 15 chars by the kernel).
std::vector<int> find_pids_by_name(const std::string& name);

/// Turns successive cumulative readings into percentages of one core over each interval.
class CpuRate {
 public:
  /// Returns {us_pct, sy_pct} for the interval since the previous sample (nullopt for the first).
  std::optional<std::pair<double, double>> update(const CpuTimes& t, double wall_s);

 private:
  std::optional<CpuTimes> last_;
  double last_wall_s_ = 0.0;
};

}  // namespace edgefly::recorder
