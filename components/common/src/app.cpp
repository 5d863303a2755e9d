#include "edgefly/common/app.hpp"

#include <CLI/CLI.hpp>
#include <spdlog/sinks/stdout_color_sinks.h>

#include <execinfo.h>
#include <pthread.h>
#include <unistd.h>

#include <csignal>
#include <cstring>
#include <condition_variable>
#include <iostream>
#include <mutex>
#include <thread>
#include <vector>

namespace edgefly::app {
namespace {

std::atomic<bool> g_stop{false};
std::mutex g_mutex;
std::condition_variable g_cv;

// SIGINT and SIGTERM are blocked before the first thread starts (every later thread, the DDS ones
// too, inherits the mask), and one thread takes them with sigwait: no handler, no polling.
void start_signal_watcher() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  std::thread([set] {
    int sig = 0;
    sigwait(&set, &sig);
    {
      std::lock_guard<std::mutex> lock(g_mutex);
      g_stop.store(true);
    }
    g_cv.notify_all();
  }).detach();
}

}  // namespace

// A fatal signal (SIGSEGV, SIGBUS, SIGILL, SIGFPE, SIGABRT) writes its name and the stack to stderr
// before the process dies as it would have (the same signal, so exit status and core dumps are
// unchanged): a crash in a clean-clone CI run, where no core is kept, then names its functions
// (libfastrtps's exported ones too) in the component's log. Only async-signal-safe calls after the
// start; backtrace() is called once here so that it has loaded its unwinder before any crash.
// Not under a sanitizer: its own handler reports more and must stay installed.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define EDGEFLY_SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer) || __has_feature(memory_sanitizer)
#define EDGEFLY_SANITIZED 1
#endif
#endif

namespace {

void on_fatal_signal(int sig) {
  const char* name = sig == SIGSEGV ? "SIGSEGV" : sig == SIGBUS ? "SIGBUS" : sig == SIGILL ? "SIGILL"
                     : sig == SIGFPE ? "SIGFPE" : "SIGABRT";
  const char head[] = "\n*** fatal signal ";
  const char tail[] = "; stack (most recent call first):\n";
  (void)!write(STDERR_FILENO, head, sizeof head - 1);
  (void)!write(STDERR_FILENO, name, std::strlen(name));
  (void)!write(STDERR_FILENO, tail, sizeof tail - 1);
  void* frames[64];
  const int n = backtrace(frames, 64);
  backtrace_symbols_fd(frames, n, STDERR_FILENO);
  // SA_RESETHAND restored the default action: the same signal again ends the process as it would have.
  raise(sig);
}

}  // namespace

void install_crash_reporter() {
#ifndef EDGEFLY_SANITIZED
  void* warm[1];
  (void)backtrace(warm, 1);
  // The main thread's own signal stack, so its stack overflowing still reports (other threads report
  // any other fault on their stacks).
  static std::vector<char> alt(1 << 16);
  stack_t ss{};
  ss.ss_sp = alt.data();
  ss.ss_size = alt.size();
  sigaltstack(&ss, nullptr);
  struct sigaction sa {};
  sa.sa_handler = on_fatal_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESETHAND | SA_ONSTACK;
  for (int sig : {SIGSEGV, SIGBUS, SIGILL, SIGFPE, SIGABRT}) sigaction(sig, &sa, nullptr);
#endif
}


Context::Context(const Identity& id, const CommonOptions& options)
    : id_(id), options_(options), start_(std::chrono::steady_clock::now()) {
  log_ = spdlog::stderr_color_mt(id.role);
  log_->set_pattern("%H:%M:%S.%e %^%l%$ [%n] %v");
  log_->set_level(spdlog::level::from_str(options.log_level));
  std::vector<std::pair<std::string, std::string>> labels{{"vehicle", options.ns}, {"component", id.role}};
  if (id.multi_vehicle) labels.erase(labels.begin());
  registry_ = std::make_unique<metrics::Registry>(std::move(labels));
  if (options.duration_s > 0) {
    const auto deadline = start_ + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                       std::chrono::duration<double>(options.duration_s));
    std::thread([deadline] {
      std::unique_lock<std::mutex> lock(g_mutex);
      g_cv.wait_until(lock, deadline, [] { return g_stop.load(); });
      g_stop.store(true);
      lock.unlock();
      g_cv.notify_all();
    }).detach();
  }
}

Context::~Context() {
  http_.reset();
  participant_.reset();
}

dds::Participant& Context::participant() {
  if (!participant_) {
    participant_ = std::make_unique<dds::Participant>(options_.dds, id_.role);
    log_->info("DDS: {}", participant_->summary());
  }
  return *participant_;
}

void Context::serve_http(std::function<metrics::Health()> health) {
  if (options_.metrics_port == 0) return;
  http_ = std::make_unique<metrics::HttpEndpoint>(options_.metrics_bind, options_.metrics_port, *registry_,
                                                  std::move(health));
  log_->info("serving /healthz and /metrics on http://{}:{}", options_.metrics_bind, http_->port());
}

bool Context::shutdown_requested() const { return g_stop.load(); }

bool Context::sleep_or_shutdown(std::chrono::nanoseconds d) const {
  std::unique_lock<std::mutex> lock(g_mutex);
  return g_cv.wait_for(lock, d, [] { return g_stop.load(); });
}

void Context::wait_for_shutdown() const {
  std::unique_lock<std::mutex> lock(g_mutex);
  g_cv.wait(lock, [] { return g_stop.load(); });
}

void Context::request_shutdown() {
  {
    std::lock_guard<std::mutex> lock(g_mutex);  // a waiter between its check and its wait sees it
    g_stop.store(true);
  }
  g_cv.notify_all();
}

std::string Context::resolve_path(const std::string& path) const {
  if (path.empty() || path.front() == '/' || options_.config_path.empty()) return path;
  const auto slash = options_.config_path.rfind('/');
  return slash == std::string::npos ? path : options_.config_path.substr(0, slash + 1) + path;
}

double Context::elapsed_s() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

int run(int argc, char** argv, const Identity& id, const DeclareFn& declare, const RunFn& run_fn) {
  CLI::App cli{id.description, id.executable};
  cli.set_version_flag("--version", std::string("edgefly ") + EDGEFLY_VERSION);
  CommonOptions common;
  params::Table table;
  table.add("namespace", &common.ns, "vehicle namespace: topics are rt/<namespace>/<name>");
  table.add("log_level", &common.log_level, "log level",
            {"trace", "debug", "info", "warn", "error", "critical", "off"});
  table.add("metrics.port", &common.metrics_port, "HTTP port for /healthz and /metrics (0 = off)", 0, 65535);
  table.add("metrics.bind", &common.metrics_bind, "address the HTTP endpoint listens on");
  table.add("duration_s", &common.duration_s, "stop after this many seconds (0 = run until SIGINT/SIGTERM)", 0.0,
            1e7);
  common.dds.bind(table);

  std::vector<std::string> config_paths;
  std::vector<std::string> overrides;
  bool print_config = false, print_schema = false, print_keys = false;
  std::string ns_flag, discovery_flag, transport_flag, log_flag;
  int domain_flag = -1, metrics_flag = -1;
  double duration_flag = -1;
  cli.add_option("-c,--config", config_paths,
                 "YAML config file (keys: --print-config); repeatable: a later file overrides the keys it sets (a "
                 "profile on top of a base config); relative paths in any of them resolve from the first");
  cli.add_option("-s,--set", overrides, "override a config key, KEY=VALUE (repeatable)");
  cli.add_option("-n,--namespace", ns_flag, "vehicle namespace (config: namespace)");
  cli.add_option("--domain-id", domain_flag, "DDS domain id (config: dds.domain_id)");
  cli.add_option("--discovery-server", discovery_flag,
                 "discovery servers host:port[;host:port] (config: dds.discovery_servers; env ROS_DISCOVERY_SERVER)");
  cli.add_option("--transport", transport_flag, "default | shm+udp | udp (config: dds.transport)");
  cli.add_option("--metrics-port", metrics_flag, "HTTP /healthz + /metrics port, 0 = off (config: metrics.port)");
  cli.add_option("--duration", duration_flag, "stop after S seconds (config: duration_s)");
  cli.add_option("--log-level", log_flag, "trace|debug|info|warn|error (config: log_level)");
  cli.add_flag("--print-config", print_config, "print the effective configuration as YAML and exit");
  cli.add_flag("--print-schema", print_schema, "print the configuration's JSON schema and exit");
  cli.add_flag("--print-keys", print_keys, "print every config key with type, default and range (markdown)");
  if (declare) declare(table, cli);

  try {
    cli.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = cli.exit(e);
    return code == 0 ? 0 : 2;
  }
  if (print_schema) {
    std::cout << table.json_schema();
    return 0;
  }
  if (print_keys) {
    std::cout << table.markdown();
    return 0;
  }
  // Flags are sugar for overrides, applied last.
  if (!ns_flag.empty()) overrides.push_back("namespace=" + ns_flag);
  if (domain_flag >= 0) overrides.push_back("dds.domain_id=" + std::to_string(domain_flag));
  if (!discovery_flag.empty()) overrides.push_back("dds.discovery_servers=\"" + discovery_flag + "\"");
  if (!transport_flag.empty()) overrides.push_back("dds.transport=" + transport_flag);
  if (metrics_flag >= 0) overrides.push_back("metrics.port=" + std::to_string(metrics_flag));
  if (duration_flag >= 0) overrides.push_back("duration_s=" + std::to_string(duration_flag));
  if (!log_flag.empty()) overrides.push_back("log_level=" + log_flag);
  try {
    table.load_or_throw(config_paths, overrides);
  } catch (const params::ConfigError& e) {
    std::cerr << id.executable << ": invalid configuration:\n" << e.what() << "\n";
    return 2;
  }
  if (print_config) {
    std::cout << table.yaml();
    return 0;
  }

  common.config_path = config_paths.empty() ? std::string() : config_paths.front();
  start_signal_watcher();
  install_crash_reporter();
  try {
    Context ctx(id, common);
    run_fn(ctx);
  } catch (const params::ConfigError& e) {
    std::cerr << id.executable << ": invalid configuration:\n" << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << id.executable << ": error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

}  // namespace edgefly::app
