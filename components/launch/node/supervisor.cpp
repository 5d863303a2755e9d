// The process supervisor behind edgefly-launch (see supervisor.hpp). One poll() loop owns every
// child: output pipes, the self-pipe of signal handlers, readiness checks and the stop sequence.
// Each child leads its own process group so that a stop reaches helpers it forks (sh -c ...), and
// so that a terminal Ctrl-C reaches only the launcher, which then stops children in order.
#include "edgefly/launch/supervisor.hpp"

#include <fcntl.h>
#include <httplib.h>
#include <poll.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fmt/format.h>
#include <future>
#include <map>
#include <string>

#include "edgefly/launch/exit_policy.hpp"
#include "edgefly/launch/launch_file.hpp"
#include "edgefly/launch/output_lines.hpp"

namespace edgefly::launch {

namespace {

using Clock = std::chrono::steady_clock;

constexpr auto kTick = std::chrono::milliseconds(25);          // poll cap: bounds readiness/stop latency
constexpr auto kHttpProbePeriod = std::chrono::milliseconds(200);
constexpr auto kKillGrace = std::chrono::seconds(2);           // SIGKILL cannot be caught; this is only D-state slack
constexpr std::size_t kReadChunk = 64 * 1024;

int g_signal_pipe_write = -1;  // written by the async-signal handler, read by the loop

extern "C" void on_signal(int signal) {
  const int saved = errno;
  const auto byte = static_cast<unsigned char>(signal);
  if (g_signal_pipe_write >= 0) (void)!::write(g_signal_pipe_write, &byte, 1);
  errno = saved;
}

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

Clock::duration from_seconds(double s) {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
}

void write_all(int fd, const std::string& text) {
  const char* p = text.data();
  std::size_t left = text.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return;  // console gone (EPIPE) or log disk full: the run itself must go on
    p += n;
    left -= static_cast<std::size_t>(n);
  }
}

bool group_alive(pid_t pgid) { return pgid > 0 && (::kill(-pgid, 0) == 0 || errno == EPERM); }

std::string describe_check(const ProcessSpec& p) {
  switch (p.ready.kind) {
    case ReadyCheck::Kind::kLogContains: return fmt::format("no log line contained \"{}\"", p.ready.text);
    case ReadyCheck::Kind::kHttp: return fmt::format("GET {} did not answer 2xx", p.ready.text);
    case ReadyCheck::Kind::kDelay: return fmt::format("delay of {} s", p.ready.delay_s);
    case ReadyCheck::Kind::kStarted: return "started";
  }
  return "";
}

struct Proc {
  const ProcessSpec* spec = nullptr;
  const ExecPlan* plan = nullptr;
  std::size_t colour = 0;

  enum class Phase { kPending, kStarting, kReady, kBackoff, kExited };
  Phase phase = Phase::kPending;
  pid_t pid = -1;   // the leader while it is not reaped
  pid_t pgid = -1;  // kept after the leader is reaped, so leftovers of the group can be stopped
  int out_fd = -1;  // read end of the merged stdout/stderr pipe
  int log_fd = -1;
  LineSplitter splitter;
  TailBuffer tail{20};
  Clock::time_point started_at{};
  Clock::time_point restart_at{};
  int restarts = 0;
  bool ready_once = false;  // dependents may start once this has been ready (restarts do not hold them)
  std::optional<ExitStatus> last_exit;

  std::future<bool> http_probe;
  Clock::time_point next_probe{};

  bool stop_sent = false;
  bool kill_sent = false;
  Clock::time_point stop_sent_at{};
  Clock::time_point stop_deadline{};
};

class Supervisor {
 public:
  Supervisor(const LaunchSpec& spec, const std::vector<ExecPlan>& plans, const std::vector<std::size_t>& order,
             const RunOptions& options)
      : spec_(spec), order_(order), options_(options) {
    procs_.resize(spec.processes.size());
    width_ = std::string("launch").size();
    for (std::size_t i = 0; i < procs_.size(); ++i) {
      procs_[i].spec = &spec.processes[i];
      procs_[i].plan = &plans[i];
      procs_[i].colour = i;
      procs_[i].tail = TailBuffer(options.tail_lines);
      width_ = std::max(width_, spec.processes[i].name.size());
    }
    duration_s_ = options.duration_s ? options.duration_s : spec.duration_s;
  }

  int run() {
    if (!prepare()) return kExitUsage;
    loop();
    finish();
    return exit_code_;
  }

 private:
  // ---- setup and teardown -----------------------------------------------------------------------
  bool prepare() {
    std::error_code ec;
    const auto logs = std::filesystem::path(spec_.run_dir) / "logs";
    std::filesystem::create_directories(logs, ec);
    if (ec) {
      say_error(fmt::format("cannot create {}: {} (check run_dir in {})", logs.string(), ec.message(), spec_.source));
      return false;
    }
    launch_log_fd_ = ::open((logs / "launch.log").c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    for (auto& p : procs_) {
      p.log_fd = ::open(p.plan->log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
      if (p.log_fd < 0) {
        say_error(fmt::format("cannot open {}: {}", p.plan->log_path, std::strerror(errno)));
        return false;
      }
    }
    int fds[2];
    if (::pipe2(fds, O_CLOEXEC | O_NONBLOCK) != 0) {
      say_error(fmt::format("pipe: {}", std::strerror(errno)));
      return false;
    }
    signal_read_ = fds[0];
    g_signal_pipe_write = fds[1];
    struct sigaction sa {};
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESTART;
    for (const int s : {SIGINT, SIGTERM, SIGHUP, SIGCHLD}) ::sigaction(s, &sa, &saved_actions_[s]);
    struct sigaction ignore {};
    ignore.sa_handler = SIG_IGN;
    ::sigaction(SIGPIPE, &ignore, &saved_actions_[SIGPIPE]);  // a closed console must not kill the launcher
    // Orphaned grandchildren (a shell's background job) are re-parented to us and reaped by our
    // waitpid(-1) loop, so a stopped group really is empty when kill(-pgid, 0) says so.
    (void)::prctl(PR_SET_CHILD_SUBREAPER, 1);
    run_started_ = Clock::now();
    return true;
  }

  void finish() {
    for (auto& p : procs_) {
      drain(p);
      const std::string rest = p.splitter.flush();
      if (!rest.empty()) on_line(p, rest);
      if (p.out_fd >= 0) ::close(p.out_fd);
      if (p.log_fd >= 0) ::close(p.log_fd);
      p.out_fd = p.log_fd = -1;
    }
    if (exit_code_ == kExitOk) {
      say(fmt::format("stopped cleanly after {:.1f} s ({})", seconds_since(run_started_), stop_reason_));
    } else {
      say_error(fmt::format("run FAILED (exit {}): {}", exit_code_, stop_reason_));
    }
    for (const auto& [s, action] : saved_actions_) ::sigaction(s, &action, nullptr);
    ::close(signal_read_);
    ::close(g_signal_pipe_write);
    g_signal_pipe_write = -1;
    if (launch_log_fd_ >= 0) ::close(launch_log_fd_);
  }

  // ---- console ----------------------------------------------------------------------------------
  void emit(const std::string& console_line, const std::string& plain_line) {
    write_all(options_.console_fd, console_line + "\n");
    if (launch_log_fd_ >= 0) write_all(launch_log_fd_, plain_line + "\n");
  }
  void say(const std::string& text, const char* colour = "\x1b[1m") {
    const std::string plain = line_prefix("launch", width_, 0, false) + text;
    emit(options_.colour ? std::string(colour) + plain + "\x1b[0m" : plain, plain);
  }
  void say_error(const std::string& text) { say(text, "\x1b[1;31m"); }
  void say_warning(const std::string& text) { say(text, "\x1b[1;33m"); }

  void on_line(Proc& p, const std::string& line) {
    emit(line_prefix(p.spec->name, width_, p.colour, options_.colour) + line,
         line_prefix(p.spec->name, width_, p.colour, false) + line);
    p.tail.push(line);
    if (p.phase == Proc::Phase::kStarting && p.spec->ready.kind == ReadyCheck::Kind::kLogContains &&
        line.find(p.spec->ready.text) != std::string::npos) {
      mark_ready(p);
    }
  }

  // ---- output -----------------------------------------------------------------------------------
  // Reads what is available now; closes the pipe on EOF (every writer, grandchildren too, is gone).
  void drain(Proc& p) {
    char buffer[kReadChunk];
    while (p.out_fd >= 0) {
      const ssize_t n = ::read(p.out_fd, buffer, sizeof buffer);
      if (n < 0 && errno == EINTR) continue;
      if (n < 0) return;  // EAGAIN: nothing more for now
      if (n == 0) {
        ::close(p.out_fd);
        p.out_fd = -1;
        const std::string rest = p.splitter.flush();
        if (!rest.empty()) on_line(p, rest);
        return;
      }
      write_all(p.log_fd, std::string(buffer, static_cast<std::size_t>(n)));
      for (auto& line : p.splitter.feed(std::string_view(buffer, static_cast<std::size_t>(n)))) on_line(p, line);
      // A readiness marker printed without a newline (a prompt, a progress line) still counts.
      if (p.phase == Proc::Phase::kStarting && p.spec->ready.kind == ReadyCheck::Kind::kLogContains &&
          p.splitter.partial().find(p.spec->ready.text) != std::string::npos) {
        mark_ready(p);
      }
      if (static_cast<std::size_t>(n) < sizeof buffer) return;
    }
  }

  // ---- spawning ---------------------------------------------------------------------------------
  bool spawn(Proc& p) {
    const ExecPlan& plan = *p.plan;
    std::vector<char*> argv;
    for (const auto& a : plan.argv) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    std::vector<char*> envp;
    for (const auto& e : plan.envp) envp.push_back(const_cast<char*>(e.c_str()));
    envp.push_back(nullptr);

    int out[2];
    int err[2];  // exec-failure report: CLOEXEC, so EOF means exec succeeded
    if (::pipe2(out, O_CLOEXEC) != 0) return spawn_failed(p, fmt::format("pipe: {}", std::strerror(errno)));
    if (::pipe2(err, O_CLOEXEC) != 0) {
      ::close(out[0]);
      ::close(out[1]);
      return spawn_failed(p, fmt::format("pipe: {}", std::strerror(errno)));
    }
    const pid_t launcher = ::getpid();
    const pid_t pid = ::fork();
    if (pid < 0) {
      for (const int fd : {out[0], out[1], err[0], err[1]}) ::close(fd);
      return spawn_failed(p, fmt::format("fork: {}", std::strerror(errno)));
    }
    if (pid == 0) {
      // Child: async-signal-safe calls only until exec.
      ::setpgid(0, 0);
      ::prctl(PR_SET_PDEATHSIG, SIGTERM);  // if the launcher is SIGKILLed, do not fly on unsupervised
      if (::getppid() != launcher) ::_exit(127);
      struct sigaction dfl {};
      dfl.sa_handler = SIG_DFL;
      for (const int s : {SIGINT, SIGTERM, SIGHUP, SIGCHLD, SIGPIPE}) ::sigaction(s, &dfl, nullptr);
      sigset_t none;
      sigemptyset(&none);
      ::sigprocmask(SIG_SETMASK, &none, nullptr);
      const int devnull = ::open("/dev/null", O_RDONLY);
      if (devnull >= 0) ::dup2(devnull, 0);
      ::dup2(out[1], 1);
      ::dup2(out[1], 2);
      int error = 0;
      if (!plan.cwd.empty() && ::chdir(plan.cwd.c_str()) != 0) {
        error = errno;
      } else {
        ::execve(argv[0], argv.data(), envp.data());
        error = errno;
      }
      (void)!::write(err[1], &error, sizeof error);
      ::_exit(127);
    }
    ::setpgid(pid, pid);  // also in the parent: no window in which a stop signal misses the group
    ::close(out[1]);
    ::close(err[1]);
    int error = 0;
    ssize_t n;
    do {
      n = ::read(err[0], &error, sizeof error);
    } while (n < 0 && errno == EINTR);
    ::close(err[0]);
    if (n == static_cast<ssize_t>(sizeof error)) {
      ::close(out[0]);
      int status = 0;
      ::waitpid(pid, &status, 0);
      return spawn_failed(p, fmt::format("{}({}): {}", plan.cwd.empty() ? "execve" : "chdir/execve",
                                         plan.cwd.empty() ? plan.argv[0] : plan.cwd + ", " + plan.argv[0],
                                         std::strerror(error)));
    }
    ::fcntl(out[0], F_SETFL, ::fcntl(out[0], F_GETFL) | O_NONBLOCK);
    if (p.out_fd >= 0) ::close(p.out_fd);  // the previous run's pipe (a helper may have kept it open)
    p.out_fd = out[0];
    p.pid = pid;
    p.pgid = pid;
    p.started_at = Clock::now();
    p.next_probe = p.started_at;
    p.phase = Proc::Phase::kStarting;
    if (std::find(started_.begin(), started_.end(), &p) == started_.end()) started_.push_back(&p);
    say(fmt::format("started {} (pid {}){}", p.spec->name, pid,
                    p.restarts > 0 ? fmt::format(", restart {} of {}", p.restarts, p.spec->max_restarts) : ""));
    if (p.spec->ready.kind == ReadyCheck::Kind::kStarted) mark_ready(p);
    return true;
  }

  bool spawn_failed(Proc& p, const std::string& why) {
    p.phase = Proc::Phase::kExited;
    fail(kExitProcessFailed, fmt::format("{} could not be started: {}", p.spec->name, why));
    return false;
  }

  void mark_ready(Proc& p) {
    p.phase = Proc::Phase::kReady;
    p.ready_once = true;
    std::string how;
    switch (p.spec->ready.kind) {
      case ReadyCheck::Kind::kLogContains: how = fmt::format("log line contains \"{}\"", p.spec->ready.text); break;
      case ReadyCheck::Kind::kHttp: how = fmt::format("GET {} answered", p.spec->ready.text); break;
      case ReadyCheck::Kind::kDelay: how = fmt::format("waited {} s", p.spec->ready.delay_s); break;
      case ReadyCheck::Kind::kStarted: return;  // "started" already said it
    }
    say(fmt::format("{} is ready ({}, {:.2f} s after start)", p.spec->name, how, seconds_since(p.started_at)));
  }

  // ---- the run ----------------------------------------------------------------------------------
  void start_eligible() {
    for (const auto i : order_) {
      Proc& p = procs_[i];
      if (stopping_) return;
      if (p.phase == Proc::Phase::kBackoff && Clock::now() >= p.restart_at) {
        if (p.log_fd >= 0) {
          write_all(p.log_fd, fmt::format("--- edgefly-launch: restart {} of {} ---\n", p.restarts, p.spec->max_restarts));
        }
        spawn(p);
        continue;
      }
      if (p.phase != Proc::Phase::kPending) continue;
      const bool deps_ready = std::all_of(p.spec->after.begin(), p.spec->after.end(), [&](const std::string& dep) {
        return std::any_of(procs_.begin(), procs_.end(), [&](const Proc& q) { return q.spec->name == dep && q.ready_once; });
      });
      if (deps_ready) spawn(p);
    }
  }

  void check_readiness() {
    const auto now = Clock::now();
    for (auto& p : procs_) {
      if (stopping_ || p.phase != Proc::Phase::kStarting) continue;
      const auto& ready = p.spec->ready;
      if (ready.kind == ReadyCheck::Kind::kDelay && now - p.started_at >= from_seconds(ready.delay_s)) {
        mark_ready(p);
        continue;
      }
      if (ready.kind == ReadyCheck::Kind::kHttp) {
        if (p.http_probe.valid() &&
            p.http_probe.wait_for(std::chrono::seconds(0)) == std::future_status::ready) {
          const bool ok = p.http_probe.get();
          p.next_probe = now + kHttpProbePeriod;
          if (ok) {
            mark_ready(p);
            continue;
          }
        }
        if (!p.http_probe.valid() && now >= p.next_probe) {
          const auto url = parse_http_url(ready.text).value_or(HttpUrl{});
          p.http_probe = std::async(std::launch::async, [url] {
            httplib::Client client(url.host, url.port);
            client.set_connection_timeout(0, 300 * 1000);  // loopback: a refused or silent port shows fast
            client.set_read_timeout(1, 0);
            const auto res = client.Get(url.path.c_str());
            return res && res->status >= 200 && res->status < 300;
          });
        }
      }
      if (ready.kind != ReadyCheck::Kind::kDelay && now - p.started_at >= from_seconds(p.spec->ready_timeout_s)) {
        fail(kExitReadyTimeout,
             fmt::format("{} not ready after {} s (ready check: {})", p.spec->name, p.spec->ready_timeout_s,
                         describe_check(*p.spec)),
             &p);
        return;
      }
    }
  }

  void check_duration() {
    if (stopping_ || !duration_s_) return;
    if (!all_ready_at_) {
      const bool all = std::all_of(procs_.begin(), procs_.end(), [](const Proc& p) { return p.ready_once; });
      if (!all) return;
      all_ready_at_ = Clock::now();
      say(fmt::format("all {} processes ready; the run ends in {} s", procs_.size(), *duration_s_));
    }
    if (Clock::now() - *all_ready_at_ >= from_seconds(*duration_s_)) {
      begin_stop(kExitOk, fmt::format("duration of {} s reached", *duration_s_));
    }
  }

  void announce_all_ready() {
    if (announced_ready_ || duration_s_ || stopping_) return;
    if (std::all_of(procs_.begin(), procs_.end(), [](const Proc& p) { return p.ready_once; })) {
      announced_ready_ = true;
      say(fmt::format("all {} processes ready (Ctrl-C stops them)", procs_.size()));
    }
  }

  void reap() {
    int status = 0;
    pid_t pid;
    while ((pid = ::waitpid(-1, &status, WNOHANG)) > 0) {
      for (auto& p : procs_) {
        if (p.pid == pid) on_exit_of(p, exit_status_from_wait(status));
      }
      // Other pids are orphaned grandchildren adopted as subreaper: reaping them is all we owe.
    }
  }

  void on_exit_of(Proc& p, const ExitStatus& status) {
    p.pid = -1;
    p.last_exit = status;
    drain(p);
    if (stopping_) {
      p.phase = Proc::Phase::kExited;
      if (p.stop_sent) {
        say(fmt::format("{} stopped ({}, {:.2f} s after {})", p.spec->name, describe(status),
                        seconds_since(p.stop_sent_at),
                        p.kill_sent ? "SIGKILL" : signal_name(p.spec->stop_signal)));
      } else {
        say(fmt::format("{} {} while the run was stopping", p.spec->name, describe(status)));
      }
      return;
    }
    switch (on_exit(*p.spec, status, p.restarts)) {
      case ExitAction::kEndRun:
        p.phase = Proc::Phase::kExited;
        begin_stop(kExitOk, fmt::format("primary process {} finished with code 0", p.spec->name));
        return;
      case ExitAction::kRestart:
        ++p.restarts;
        say_warning(fmt::format("{} {} after {:.2f} s; restarting in {} s (restart {} of {})", p.spec->name,
                                describe(status), seconds_since(p.started_at), p.spec->restart_delay_s, p.restarts,
                                p.spec->max_restarts));
        if (group_alive(p.pgid)) ::kill(-p.pgid, SIGKILL);  // leftovers of the dead run must not hold ports
        p.pgid = -1;
        p.phase = Proc::Phase::kBackoff;
        p.restart_at = Clock::now() + from_seconds(p.spec->restart_delay_s);
        return;
      case ExitAction::kFail: {
        p.phase = Proc::Phase::kExited;
        const std::string why = p.spec->role == Role::kPrimary ? "primary failed"
                                : p.spec->restart == RestartPolicy::kOnFailure
                                    ? fmt::format("no restarts left of {}", p.spec->max_restarts)
                                    : "services must run until stopped";
        fail(kExitProcessFailed,
             fmt::format("{} {} unexpectedly after {:.2f} s ({})", p.spec->name, describe(status),
                         seconds_since(p.started_at), why),
             &p);
        return;
      }
    }
  }

  void report_tail(const Proc& p) {
    const auto& lines = p.tail.lines();
    say_error(fmt::format("---- last {} lines of {} ({}) ----", lines.size(), p.spec->name, p.plan->log_path));
    for (const auto& line : lines) say_error("  " + line);
    say_error(fmt::format("---- end of {} ----", p.spec->name));
  }

  /// Says what failed first, then the evidence (the tail of `culprit`'s log), then stops the rest.
  void fail(int code, const std::string& reason, const Proc* culprit = nullptr) {
    if (stopping_) return;
    say_error("FAILED: " + reason);
    if (culprit != nullptr) report_tail(*culprit);
    begin_stop(code, reason);
  }

  void begin_stop(int code, const std::string& reason) {
    if (stopping_) return;  // the first reason is the one the user needs
    stopping_ = true;
    exit_code_ = code;
    stop_reason_ = reason;
    say(fmt::format("stopping {} process(es) in reverse start order{}", started_.size(),
                    code == kExitOk ? " (" + reason + ")" : ""));
    stop_queue_.assign(started_.rbegin(), started_.rend());
    for (auto& p : procs_) {
      if (p.phase == Proc::Phase::kBackoff || p.phase == Proc::Phase::kPending) p.phase = Proc::Phase::kExited;
    }
  }

  void kill_everything_now() {
    say_warning("second signal: sending SIGKILL to every process now");
    const auto now = Clock::now();
    kill_deadline_ = now + kKillGrace;
    for (auto* p : stop_queue_) {
      if (p->pid > 0 || group_alive(p->pgid)) {
        ::kill(-p->pgid, SIGKILL);
        if (!p->stop_sent) {
          p->stop_sent_at = now;
          p->stop_deadline = now;
        }
        p->stop_sent = p->kill_sent = true;
      }
    }
  }

  // One process at a time, last started first: the MPC still has its discovery server while it stops.
  void advance_stop() {
    const auto now = Clock::now();
    while (!stop_queue_.empty()) {
      Proc& p = *stop_queue_.front();
      const bool leader_alive = p.pid > 0;
      const bool alive = leader_alive || group_alive(p.pgid);
      if (!alive) {
        p.pgid = -1;
        stop_queue_.erase(stop_queue_.begin());
        continue;
      }
      if (!p.stop_sent) {
        ::kill(-p.pgid, p.spec->stop_signal);
        p.stop_sent = true;
        p.stop_sent_at = now;
        p.stop_deadline = now + from_seconds(p.spec->stop_timeout_s);
        return;
      }
      if (!p.kill_sent && now >= p.stop_deadline) {
        say_warning(fmt::format("{} did not stop within {} s of {}; sending SIGKILL", p.spec->name,
                                p.spec->stop_timeout_s, signal_name(p.spec->stop_signal)));
        ::kill(-p.pgid, SIGKILL);
        p.kill_sent = true;
        kill_deadline_ = now + kKillGrace;
        return;
      }
      if (p.kill_sent && now >= std::max(kill_deadline_, p.stop_deadline)) {
        say_error(fmt::format("{} (process group {}) still exists after SIGKILL; giving up on it", p.spec->name, p.pgid));
        stop_queue_.erase(stop_queue_.begin());
        continue;
      }
      return;  // waiting for this one
    }
  }

  void handle_signals() {
    unsigned char buffer[64];
    ssize_t n;
    while ((n = ::read(signal_read_, buffer, sizeof buffer)) > 0) {
      for (ssize_t i = 0; i < n; ++i) {
        const int s = buffer[i];
        if (s == SIGCHLD) continue;  // reap() runs every iteration anyway
        if (!stopping_) {
          begin_stop(kExitOk, fmt::format("received {}", signal_name(s)));
        } else if (!hurried_) {
          hurried_ = true;
          kill_everything_now();
        }
      }
    }
  }

  void loop() {
    while (true) {
      if (!stopping_) {
        start_eligible();
        check_readiness();
        announce_all_ready();
        check_duration();
      }
      if (stopping_) {
        advance_stop();
        if (stop_queue_.empty()) return;
      }

      std::vector<pollfd> fds;
      fds.push_back({signal_read_, POLLIN, 0});
      std::vector<Proc*> owners;
      for (auto& p : procs_) {
        if (p.out_fd >= 0) {
          fds.push_back({p.out_fd, POLLIN, 0});
          owners.push_back(&p);
        }
      }
      const int ready = ::poll(fds.data(), static_cast<nfds_t>(fds.size()), static_cast<int>(kTick.count()));
      if (ready < 0 && errno != EINTR) {
        fail(kExitInternal, fmt::format("poll: {}", std::strerror(errno)));
      }
      if (ready > 0) {
        for (std::size_t i = 1; i < fds.size(); ++i) {
          if (fds[i].revents & (POLLIN | POLLHUP | POLLERR)) drain(*owners[i - 1]);
        }
      }
      handle_signals();
      reap();
    }
  }

  const LaunchSpec& spec_;
  const std::vector<std::size_t>& order_;
  RunOptions options_;
  std::vector<Proc> procs_;
  std::vector<Proc*> started_;     // in first-start order; the stop order is its reverse
  std::vector<Proc*> stop_queue_;
  std::size_t width_ = 0;
  std::optional<double> duration_s_;
  std::optional<Clock::time_point> all_ready_at_;
  Clock::time_point run_started_{};
  Clock::time_point kill_deadline_{};
  bool stopping_ = false;
  bool hurried_ = false;
  bool announced_ready_ = false;
  int exit_code_ = kExitOk;
  std::string stop_reason_ = "no process left";
  int signal_read_ = -1;
  int launch_log_fd_ = -1;
  std::map<int, struct sigaction> saved_actions_;
};

}  // namespace

int run_launch(const LaunchSpec& spec, const std::vector<ExecPlan>& plans, const std::vector<std::size_t>& order,
               const RunOptions& options) {
  Supervisor supervisor(spec, plans, order, options);
  return supervisor.run();
}

}  // namespace edgefly::launch
