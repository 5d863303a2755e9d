// Thread placement and priority (see scheduling.hpp). Linux-only calls, kept out of the nodes.
#include "edgefly/fleet/scheduling.hpp"

#include "edgefly/common/params.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>
#include <sstream>
#include <stdexcept>

namespace edgefly::fleet {

void bind(params::Table& t, SchedParams& p) {
  const auto cpu_rule = [&t](const char* key, const std::string* field) {
    t.rule([key, field]() -> std::optional<std::string> {
      try {
        parse_cpu_list(*field);
      } catch (const std::invalid_argument& e) {
        return std::string(key) + ": " + e.what();
      }
      return std::nullopt;
    });
  };
  t.add("sched.process_cpus", &p.process_cpus,
        "CPU list (e.g. \"0-1\") for the whole process, DDS threads included; empty = any CPU");
  t.add("sched.worker_cpus", &p.worker_cpus,
        "CPU list the worker threads are pinned to, worker k on the (k mod n)-th entry; empty = not pinned");
  t.add("sched.policy", &p.policy, "scheduling policy of the worker threads (fifo/rr need CAP_SYS_NICE)",
        {"other", "fifo", "rr"});
  t.add("sched.priority", &p.priority, "real-time priority with policy fifo or rr", 0, 99);
  t.add("sched.nice", &p.nice, "nice value of the worker threads with policy other (negative needs CAP_SYS_NICE)", -20, 19);
  t.add("sched.scope", &p.scope,
        "workers: policy/priority/nice for the worker threads only; process: also for every thread created after "
        "start-up, Fast DDS's included (a starved DDS receive thread delays every vehicle)",
        {"workers", "process"});
  cpu_rule("sched.process_cpus", &p.process_cpus);
  cpu_rule("sched.worker_cpus", &p.worker_cpus);
  t.rule([&p]() -> std::optional<std::string> {
    if (p.policy != "other" && p.priority < 1)
      return "sched.priority: " + std::to_string(p.priority) + " with sched.policy " + p.policy +
             " (set 1..99, or policy other)";
    return std::nullopt;
  });
}

std::vector<int> parse_cpu_list(const std::string& text) {
  std::vector<int> out;
  std::stringstream ss(text);
  std::string item;
  const auto number = [&](const std::string& s) {
    if (s.empty() || s.find_first_not_of("0123456789") != std::string::npos || s.size() > 4)
      throw std::invalid_argument("'" + text + "' is not a CPU list such as \"0,2-3\" (bad item '" + s + "')");
    return std::stoi(s);
  };
  while (std::getline(ss, item, ',')) {
    const auto trim = [](std::string s) {
      const auto b = s.find_first_not_of(' '), e = s.find_last_not_of(' ');
      return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
    };
    item = trim(item);
    if (item.empty()) continue;
    const auto dash = item.find('-');
    if (dash == std::string::npos) {
      out.push_back(number(item));
    } else {
      const int a = number(trim(item.substr(0, dash))), b = number(trim(item.substr(dash + 1)));
      if (b < a) throw std::invalid_argument("'" + text + "': range " + item + " runs backwards");
      for (int c = a; c <= b; ++c) out.push_back(c);
    }
  }
  for (int c : out)
    if (c >= CPU_SETSIZE) throw std::invalid_argument("'" + text + "': CPU " + std::to_string(c) + " out of range");
  return out;
}

namespace {
cpu_set_t to_set(const std::vector<int>& cpus) {
  cpu_set_t set;
  CPU_ZERO(&set);
  for (int c : cpus) CPU_SET(c, &set);
  return set;
}
}  // namespace

std::string pin_current_thread(const std::vector<int>& cpus) {
  if (cpus.empty()) return "";
  const cpu_set_t set = to_set(cpus);
  const int rc = pthread_setaffinity_np(pthread_self(), sizeof(set), &set);
  return rc == 0 ? "" : std::string("pthread_setaffinity_np: ") + std::strerror(rc);
}

std::string pin_process(const std::vector<int>& cpus) {
  if (cpus.empty()) return "";
  const cpu_set_t set = to_set(cpus);
  // The calling thread's mask is what new threads inherit; that is the process-wide effect we want.
  if (sched_setaffinity(0, sizeof(set), &set) != 0) return std::string("sched_setaffinity: ") + std::strerror(errno);
  return "";
}

std::string apply_priority(const SchedParams& p) {
  if (p.policy == "other") {
    if (p.nice == 0) return "";
    // On Linux nice is per thread: PRIO_PROCESS with the thread id.
    const auto tid = static_cast<id_t>(syscall(SYS_gettid));
    if (setpriority(PRIO_PROCESS, tid, p.nice) != 0) return std::string("setpriority: ") + std::strerror(errno);
    return "";
  }
  sched_param sp{};
  sp.sched_priority = p.priority;
  const int policy = p.policy == "fifo" ? SCHED_FIFO : SCHED_RR;
  const int rc = pthread_setschedparam(pthread_self(), policy, &sp);
  return rc == 0 ? "" : std::string("pthread_setschedparam(") + p.policy + ", " + std::to_string(p.priority) +
                            "): " + std::strerror(rc);
}

std::vector<std::string> place_process(const SchedParams& p) {
  std::vector<std::string> warnings;
  if (const std::string e = pin_process(parse_cpu_list(p.process_cpus)); !e.empty())
    warnings.push_back("sched.process_cpus: " + e + " (running unpinned)");
  if (p.scope == "process")
    if (const std::string e = apply_priority(p); !e.empty())
      warnings.push_back("sched.scope process: " + e + " (running at normal priority)");
  return warnings;
}

std::vector<std::string> place_thread(const SchedParams& p, const std::vector<int>& cpus) {
  std::vector<std::string> warnings;
  if (const std::string e = pin_current_thread(cpus); !e.empty())
    warnings.push_back("sched.worker_cpus: " + e + " (running unpinned)");
  if (const std::string e = apply_priority(p); !e.empty())
    warnings.push_back("sched.policy/priority/nice not applied: " + e + " (running at normal priority)");
  return warnings;
}

int current_cpu() { return sched_getcpu(); }

double thread_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

void process_cpu_s(double* user_s, double* system_s) {
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  *user_s = static_cast<double>(ru.ru_utime.tv_sec) + 1e-6 * static_cast<double>(ru.ru_utime.tv_usec);
  *system_s = static_cast<double>(ru.ru_stime.tv_sec) + 1e-6 * static_cast<double>(ru.ru_stime.tv_usec);
}

}  // namespace edgefly::fleet
