// edgefly-stall-monitor: measures host stalls beside a timed test, so that a timing check that fails
// can be told apart: a stall of the machine (the vCPU did not run, or the kernel held it) or a fault
// of edgefly. One thread per CPU this process may run on, each pinned to its CPU and, when permitted,
// at SCHED_FIFO 99: it sleeps 1 ms to absolute CLOCK_MONOTONIC deadlines and records every oversleep
// above --threshold-ms. At FIFO 99 no task inside the VM can delay it (it preempts them all), so an
// oversleep means the CPU itself did not run it. Without the privilege it runs at normal priority, says
// so in its header ("prioritized": false), and then its stalls may also be ordinary load inside the VM.
// It also samples /proc/stat's steal time once a second.
//
// Output (--out FILE): JSON lines, flushed every 50 ms, so a verdict can read the file while the
// monitor still runs (test/tools/stalls.py reads it). Every line is an object with a "type":
//   header  once, first: tool, pid, cpus, prioritized, policy, policy_error, threshold_ms, period_ms,
//           duration_s, start_realtime_ns, start_monotonic_ns
//   stall   cpu, start_realtime_ns, end_realtime_ns, start_monotonic_ns, end_monotonic_ns, length_ms:
//           the thread's deadline (start) and the moment it ran again (end); length = end - start
//   steal   t_realtime_ns, interval_s, total_ms, per_cpu_ms ({"0": ms, ...}): steal time over the last
//           interval; also the monitor's heartbeat (the file is complete up to t_realtime_ns)
//   end     last: reason (duration | signal), t_realtime_ns, wall_s, stalls, dropped, cpu_s,
//           cpu_pct_of_one_core (this process's own cost), per_cpu {wakeups, max_oversleep_us,
//           histogram_us: oversleep counts below 50/100/200/500/1000/2000 us and above}
// The stall times are on CLOCK_REALTIME because the recorder's CSVs are on the wall clock.
//   edgefly-stall-monitor --out FILE [--duration-s S] [--threshold-ms MS] [--no-rt]
#include <pthread.h>
#include <sched.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <time.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <array>
#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

namespace {

using Ns = std::int64_t;
constexpr Ns kPeriod_ns = 1'000'000;     // the sleep: 1 ms
constexpr Ns kWriterPeriod_ns = 50'000'000;  // how often the file is appended and flushed
constexpr Ns kStealPeriod_ns = 1'000'000'000;
constexpr std::size_t kRing = 4096;      // stall records buffered per CPU between two writer passes
constexpr std::size_t kStack_bytes = 256 * 1024;
// Oversleep histogram bucket upper bounds [us]; the last bucket is everything above.
constexpr std::array<Ns, 6> kBuckets_us{50, 100, 200, 500, 1000, 2000};

Ns now(clockid_t clock) {
  timespec ts{};
  clock_gettime(clock, &ts);
  return Ns{ts.tv_sec} * 1'000'000'000 + ts.tv_nsec;
}

struct Stall {
  Ns start_mono, end_mono, start_rt, end_rt;
};

// One sampler thread's state. The sampler writes the ring and the counters; the writer reads them.
// Single producer, single consumer: no lock that a normal-priority writer could hold while the FIFO
// sampler waits for it.
struct Sampler {
  int cpu = -1;
  Ns threshold_ns = 0;
  pthread_t thread{};
  std::array<Stall, kRing> ring{};
  std::atomic<std::size_t> head{0};  // written by the sampler
  std::atomic<std::size_t> tail{0};  // written by the writer
  std::atomic<std::uint64_t> wakeups{0}, dropped{0}, max_over_ns{0};
  std::array<std::atomic<std::uint64_t>, kBuckets_us.size() + 1> histogram{};
  std::atomic<bool> pinned{false};
};

std::atomic<bool> g_stop{false};

void* sample(void* arg) {
  auto& s = *static_cast<Sampler*>(arg);
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(s.cpu, &set);
  s.pinned = pthread_setaffinity_np(pthread_self(), sizeof set, &set) == 0;
  Ns deadline = now(CLOCK_MONOTONIC);
  while (!g_stop.load(std::memory_order_relaxed)) {
    deadline += kPeriod_ns;
    const timespec ts{static_cast<time_t>(deadline / 1'000'000'000), static_cast<long>(deadline % 1'000'000'000)};
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    }
    const Ns woke = now(CLOCK_MONOTONIC);
    const Ns woke_rt = now(CLOCK_REALTIME);
    const Ns over = woke - deadline;
    s.wakeups.fetch_add(1, std::memory_order_relaxed);
    std::size_t b = 0;
    while (b < kBuckets_us.size() && over >= kBuckets_us[b] * 1000) ++b;
    s.histogram[b].fetch_add(1, std::memory_order_relaxed);
    if (over > 0 && static_cast<std::uint64_t>(over) > s.max_over_ns.load(std::memory_order_relaxed))
      s.max_over_ns.store(static_cast<std::uint64_t>(over), std::memory_order_relaxed);
    if (over > s.threshold_ns) {
      const std::size_t h = s.head.load(std::memory_order_relaxed);
      if (h - s.tail.load(std::memory_order_acquire) < kRing) {
        s.ring[h % kRing] = {deadline, woke, woke_rt - over, woke_rt};
        s.head.store(h + 1, std::memory_order_release);
      } else {
        s.dropped.fetch_add(1, std::memory_order_relaxed);
      }
    }
    // After an oversleep longer than a period, sleep a full period from now: catching up would
    // only spin through the missed deadlines.
    if (over > kPeriod_ns) deadline = woke;
  }
  return nullptr;
}

// /proc/stat's per-CPU steal column, in ms (USER_HZ ticks).
std::vector<std::pair<int, double>> read_steal_ms() {
  std::vector<std::pair<int, double>> out;
  std::ifstream f("/proc/stat");
  const double tick_ms = 1000.0 / static_cast<double>(sysconf(_SC_CLK_TCK));
  std::string line;
  while (std::getline(f, line)) {
    if (line.rfind("cpu", 0) != 0 || line.size() < 4 || line[3] == ' ') continue;
    std::istringstream is(line.substr(3));
    int cpu = -1;
    double v[8] = {};
    is >> cpu;
    for (double& x : v) is >> x;
    if (is) out.emplace_back(cpu, v[7] * tick_ms);  // user nice system idle iowait irq softirq steal
  }
  return out;
}

class Output {
 public:
  explicit Output(const std::string& path) : file_(std::fopen(path.c_str(), "w")) {}
  ~Output() {
    if (file_) std::fclose(file_);
  }
  bool ok() const { return file_ != nullptr; }
  void line(const nlohmann::ordered_json& j) { std::fprintf(file_, "%s\n", j.dump().c_str()); }
  void flush() { std::fflush(file_); }

 private:
  std::FILE* file_;
};

std::size_t drain(Sampler& s, Output& out) {
  std::size_t n = 0;
  const std::size_t h = s.head.load(std::memory_order_acquire);
  for (std::size_t t = s.tail.load(std::memory_order_relaxed); t != h; ++t, ++n) {
    const Stall& st = s.ring[t % kRing];
    out.line({{"type", "stall"}, {"cpu", s.cpu}, {"start_realtime_ns", st.start_rt}, {"end_realtime_ns", st.end_rt},
              {"start_monotonic_ns", st.start_mono}, {"end_monotonic_ns", st.end_mono},
              {"length_ms", static_cast<double>(st.end_mono - st.start_mono) / 1e6}});
  }
  s.tail.store(h, std::memory_order_release);
  return n;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Host-stall monitor: records every oversleep of a 1 ms sleep per CPU (JSON lines)",
               "edgefly-stall-monitor"};
  std::string out_path;
  double duration_s = 3600.0, threshold_ms = 2.0;
  int priority = 99;
  bool no_rt = false;
  app.add_option("--out", out_path, "JSON-lines file to write (truncated)")->required();
  app.add_option("--duration-s", duration_s, "stop after this long (SIGTERM/SIGINT stop it earlier)")
      ->check(CLI::Range(0.1, 86400.0));
  app.add_option("--threshold-ms", threshold_ms, "record oversleeps longer than this")->check(CLI::Range(0.05, 1000.0));
  app.add_option("--priority", priority, "SCHED_FIFO priority of the sampler threads")->check(CLI::Range(1, 99));
  app.add_flag("--no-rt", no_rt, "do not ask for SCHED_FIFO (sampler threads at normal priority)");
  CLI11_PARSE(app, argc, argv);

  // Never outlive the test that started us, even if it is killed without a chance to stop us.
  prctl(PR_SET_PDEATHSIG, SIGTERM);
  if (getppid() == 1) {
    std::fprintf(stderr, "edgefly-stall-monitor: the process that started it is gone; not starting\n");
    return 2;
  }
  // SIGTERM/SIGINT are taken by sigtimedwait below; every thread inherits the mask.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGTERM);
  sigaddset(&stop_signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);

  Output out(out_path);
  if (!out.ok()) {
    std::fprintf(stderr, "edgefly-stall-monitor: cannot write --out %s: %s\n", out_path.c_str(), std::strerror(errno));
    return 2;
  }
  cpu_set_t allowed;
  CPU_ZERO(&allowed);
  sched_getaffinity(0, sizeof allowed, &allowed);
  std::vector<std::unique_ptr<Sampler>> samplers;
  for (int cpu = 0; cpu < CPU_SETSIZE; ++cpu) {
    if (!CPU_ISSET(cpu, &allowed)) continue;
    samplers.push_back(std::make_unique<Sampler>());
    samplers.back()->cpu = cpu;
    samplers.back()->threshold_ns = static_cast<Ns>(threshold_ms * 1e6);
  }

  // Every sampler gets the same policy: FIFO for all, or (not permitted, or --no-rt) normal for all.
  std::string policy = "SCHED_OTHER", policy_error = no_rt ? "--no-rt" : "";
  bool prioritized = false;
  pthread_attr_t attr;
  pthread_attr_init(&attr);
  pthread_attr_setstacksize(&attr, kStack_bytes);
  if (!no_rt) {
    sched_param sp{};
    sp.sched_priority = priority;
    pthread_attr_setinheritsched(&attr, PTHREAD_EXPLICIT_SCHED);
    pthread_attr_setschedpolicy(&attr, SCHED_FIFO);
    pthread_attr_setschedparam(&attr, &sp);
    pthread_t probe;
    const int rc = pthread_create(&probe, &attr, +[](void*) -> void* { return nullptr; }, nullptr);
    if (rc == 0) {
      pthread_join(probe, nullptr);
      prioritized = true;
      policy = "SCHED_FIFO " + std::to_string(priority);
    } else {
      policy_error = std::string("SCHED_FIFO ") + std::to_string(priority) + ": " + std::strerror(rc);
      pthread_attr_setinheritsched(&attr, PTHREAD_INHERIT_SCHED);
    }
  }
  const Ns start_rt = now(CLOCK_REALTIME), start_mono = now(CLOCK_MONOTONIC);
  nlohmann::ordered_json cpus = nlohmann::ordered_json::array();
  for (const auto& s : samplers) cpus.push_back(s->cpu);
  out.line({{"type", "header"}, {"tool", "edgefly-stall-monitor"}, {"pid", getpid()}, {"cpus", cpus},
            {"prioritized", prioritized}, {"policy", policy}, {"policy_error", policy_error},
            {"threshold_ms", threshold_ms}, {"period_ms", kPeriod_ns / 1e6}, {"duration_s", duration_s},
            {"start_realtime_ns", start_rt}, {"start_monotonic_ns", start_mono}});
  out.flush();
  for (auto& s : samplers) {
    if (const int rc = pthread_create(&s->thread, &attr, sample, s.get()); rc != 0) {
      std::fprintf(stderr, "edgefly-stall-monitor: pthread_create: %s\n", std::strerror(rc));
      g_stop = true;
      return 2;
    }
  }
  pthread_attr_destroy(&attr);
  std::fprintf(stderr, "edgefly-stall-monitor: %zu CPUs, %s%s, threshold %.2f ms, up to %.0f s -> %s\n", samplers.size(),
               policy.c_str(), prioritized ? "" : (" (unprioritized: " + policy_error + ")").c_str(), threshold_ms,
               duration_s, out_path.c_str());

  // The writer: this (normal-priority) thread drains the rings, samples steal, waits for a stop signal.
  std::string reason = "duration";
  const Ns end_mono = start_mono + static_cast<Ns>(duration_s * 1e9);
  auto steal0 = read_steal_ms();
  Ns steal_t = now(CLOCK_MONOTONIC);
  std::uint64_t stalls = 0;
  for (;;) {
    const Ns t = now(CLOCK_MONOTONIC);
    if (t >= end_mono) break;
    const Ns wait = std::min(kWriterPeriod_ns, end_mono - t);
    const timespec ts{static_cast<time_t>(wait / 1'000'000'000), static_cast<long>(wait % 1'000'000'000)};
    if (sigtimedwait(&stop_signals, nullptr, &ts) > 0) {
      reason = "signal";
      break;
    }
    for (auto& s : samplers) stalls += drain(*s, out);
    if (now(CLOCK_MONOTONIC) - steal_t >= kStealPeriod_ns) {
      const auto steal1 = read_steal_ms();
      const Ns t1 = now(CLOCK_MONOTONIC);
      nlohmann::ordered_json per_cpu = nlohmann::ordered_json::object();
      double total = 0.0;
      for (const auto& [cpu, ms] : steal1) {
        for (const auto& [cpu0, ms0] : steal0) {
          if (cpu0 != cpu) continue;
          per_cpu[std::to_string(cpu)] = ms - ms0;
          total += ms - ms0;
        }
      }
      out.line({{"type", "steal"}, {"t_realtime_ns", now(CLOCK_REALTIME)}, {"interval_s", (t1 - steal_t) / 1e9},
                {"total_ms", total}, {"per_cpu_ms", per_cpu}});
      steal0 = steal1;
      steal_t = t1;
    }
    out.flush();
  }
  g_stop = true;
  for (auto& s : samplers) pthread_join(s->thread, nullptr);
  for (auto& s : samplers) stalls += drain(*s, out);

  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  const double cpu_s = static_cast<double>(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
                       static_cast<double>(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec) / 1e6;
  const double wall_s = static_cast<double>(now(CLOCK_MONOTONIC) - start_mono) / 1e9;
  nlohmann::ordered_json per_cpu = nlohmann::ordered_json::object();
  std::uint64_t dropped = 0;
  for (const auto& s : samplers) {
    nlohmann::ordered_json hist = nlohmann::ordered_json::array();
    for (const auto& h : s->histogram) hist.push_back(h.load());
    per_cpu[std::to_string(s->cpu)] = {{"wakeups", s->wakeups.load()}, {"pinned", s->pinned.load()},
                                       {"max_oversleep_us", static_cast<double>(s->max_over_ns.load()) / 1e3},
                                       {"histogram_us", hist}};
    dropped += s->dropped.load();
  }
  out.line({{"type", "end"}, {"reason", reason}, {"t_realtime_ns", now(CLOCK_REALTIME)}, {"wall_s", wall_s},
            {"stalls", stalls}, {"dropped", dropped}, {"cpu_s", cpu_s},
            {"cpu_pct_of_one_core", wall_s > 0 ? 100.0 * cpu_s / wall_s : 0.0},
            {"histogram_bounds_us", kBuckets_us}, {"per_cpu", per_cpu}});
  out.flush();
  std::fprintf(stderr, "edgefly-stall-monitor: %s after %.1f s: %llu stalls over %.2f ms, own CPU %.2f %% of one core\n",
               reason.c_str(), wall_s, static_cast<unsigned long long>(stalls), threshold_ms,
               wall_s > 0 ? 100.0 * cpu_s / wall_s : 0.0);
  return 0;
}
