#include "edgefly/recorder/cpu.hpp"

#include <dirent.h>
#include <unistd.h>

#include <fstream>
#include <limits>
#include <sstream>

namespace edgefly::recorder {

std::optional<CpuTimes> read_process_cpu(int pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string line;
  if (!std::getline(in, line)) return std::nullopt;
  // comm may contain spaces: fields resume after the last ')'.
  const auto close = line.rfind(')');
  if (close == std::string::npos) return std::nullopt;
  std::istringstream rest(line.substr(close + 2));
  std::string field;
  long long utime = 0, stime = 0;
  for (int i = 3; i <= 15 && rest >> field; ++i) {
    if (i == 14) utime = std::stoll(field);
    if (i == 15) stime = std::stoll(field);
  }
  const double hz = static_cast<double>(sysconf(_SC_CLK_TCK));
  return CpuTimes{static_cast<double>(utime) / hz, static_cast<double>(stime) / hz};
}

std::optional<double> read_process_rss_mib(int pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string key;
  while (in >> key) {
    if (key == "VmRSS:") {
      double kib = 0.0;
      if (in >> kib) return kib / 1024.0;
      return std::nullopt;
    }
    in.ignore(std::numeric_limits<std::streamsize>::max(), '\n');
  }
  return std::nullopt;
}

std::optional<CpuTimes> read_cgroup_cpu(const std::string& dir) {
  std::ifstream in(dir + "/cpu.stat");
  if (!in) return std::nullopt;
  std::string key;
  long long value = 0;
  CpuTimes t;
  bool any = false;
  while (in >> key >> value) {
    if (key == "user_usec") { t.user_s = static_cast<double>(value) * 1e-6; any = true; }
    if (key == "system_usec") { t.system_s = static_cast<double>(value) * 1e-6; any = true; }
  }
  if (!any) return std::nullopt;
  return t;
}

std::optional<CpuTimes> read_host_cpu() {
  std::ifstream in("/proc/stat");
  std::string cpu;
  long long user = 0, nice = 0, system = 0;
  if (!(in >> cpu >> user >> nice >> system) || cpu != "cpu") return std::nullopt;
  const double hz = static_cast<double>(sysconf(_SC_CLK_TCK));
  return CpuTimes{static_cast<double>(user + nice) / hz, static_cast<double>(system) / hz};
}

std::vector<int> find_pids_by_name(const std::string& name) {
  std::vector<int> pids;
  const std::string want = name.substr(0, 15);
  DIR* d = opendir("/proc");
  if (!d) return pids;
  while (dirent* e = readdir(d)) {
    const std::string n = e->d_name;
    if (n.empty() || n.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream in("/proc/" + n + "/comm");
    std::string comm;
    if (std::getline(in, comm) && comm == want) pids.push_back(std::stoi(n));
  }
  closedir(d);
  return pids;
}

std::optional<std::pair<double, double>> CpuRate::update(const CpuTimes& t, double wall_s) {
  std::optional<std::pair<double, double>> out;
  if (last_ && wall_s > last_wall_s_) {
    const double dt = wall_s - last_wall_s_;
    out = std::make_pair(100.0 * (t.user_s - last_->user_s) / dt, 100.0 * (t.system_s - last_->system_s) / dt);
  }
  last_ = t;
  last_wall_s_ = wall_s;
  return out;
}

}  // namespace edgefly::recorder
