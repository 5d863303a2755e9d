// The frame every edgefly executable runs in: command line (CLI11), one config schema
// (params::Table) loaded from YAML and overridden by flags, logging, the /healthz + /metrics
// endpoint, and SIGINT/SIGTERM handling. A component's main is then a few lines:
//
//   int main(int argc, char** argv) {
//     MyConfig config;
//     return edgefly::app::run(argc, argv, {"edgefly-my", "what it does", "my"},
//         [&](edgefly::params::Table& t, CLI::App& cli) { config.bind(t); },
//         [&](edgefly::app::Context& ctx) { MyNode node(ctx, config); ctx.wait_for_shutdown(); });
//   }
//
// Exit codes: 0 clean stop (signal or --duration), 2 bad command line or config (one line per
// problem, naming key, value and fix), 1 a runtime failure (one clear line).
#pragma once

#include "edgefly/common/dds.hpp"
#include "edgefly/common/metrics.hpp"
#include "edgefly/common/params.hpp"

#include <spdlog/spdlog.h>

#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <string>

// CLI11 is a large header-only library: only the files that add options include <CLI/CLI.hpp>.
namespace CLI {
class App;
}

namespace edgefly::app {

struct Identity {
  std::string executable;   // "edgefly-mpc"
  std::string description;  // one line for --help
  std::string role;         // "mpc": security identity and metrics label
  bool multi_vehicle = false;  // serves several vehicles (the fleet executables): metrics carry no
                               // process-wide vehicle label, each series names its own
};

/// Options every component has (config keys at the top level of its YAML).
struct CommonOptions {
  std::string ns = "uav1";          // vehicle namespace: topics rt/<ns>/...
  std::string log_level = "info";
  int metrics_port = 0;             // 0 = no HTTP endpoint
  std::string metrics_bind = "127.0.0.1";
  double duration_s = 0.0;          // 0 = run until a signal
  dds::ParticipantOptions dds;
  std::string config_path;          // the first --config file ("" if none): relative paths resolve from it
};

class Context {
 public:
  Context(const Identity& id, const CommonOptions& options);
  ~Context();

  const Identity& identity() const { return id_; }
  const CommonOptions& options() const { return options_; }
  const std::string& ns() const { return options_.ns; }
  std::string topic(const std::string& name) const { return dds::topic_name(options_.ns, name); }
  spdlog::logger& log() { return *log_; }
  metrics::Registry& metrics() { return *registry_; }

  /// The process's DDS participant (created on first use).
  dds::Participant& participant();
  /// Starts the HTTP endpoint with the component's health function (no-op when metrics_port == 0).
  void serve_http(std::function<metrics::Health()> health);

  /// True once SIGINT/SIGTERM arrived or --duration elapsed.
  bool shutdown_requested() const;
  /// Sleeps up to `d`; returns true if shutdown was requested meanwhile.
  bool sleep_or_shutdown(std::chrono::nanoseconds d) const;
  void wait_for_shutdown() const;
  /// Asks the process to stop (e.g. a component that finished its work).
  void request_shutdown();
  /// Seconds since start, and the configured duration (0 = unbounded).
  double elapsed_s() const;
  /// A path from the config, relative to the config file's folder (absolute paths unchanged).
  std::string resolve_path(const std::string& path) const;

 private:
  Identity id_;
  CommonOptions options_;
  std::shared_ptr<spdlog::logger> log_;
  std::unique_ptr<metrics::Registry> registry_;
  std::unique_ptr<dds::Participant> participant_;
  std::unique_ptr<metrics::HttpEndpoint> http_;
  std::chrono::steady_clock::time_point start_;
};

using DeclareFn = std::function<void(params::Table&, CLI::App&)>;
using RunFn = std::function<void(Context&)>;

/// Parses, loads and validates, then calls run(ctx). Returns the process exit code.
int run(int argc, char** argv, const Identity& id, const DeclareFn& declare, const RunFn& run);

/// A fatal signal (SIGSEGV, SIGBUS, SIGILL, SIGFPE, SIGABRT) writes its name and the stack to stderr,
/// then ends the process as it would have. run() installs it; a test tool without run() may too.
/// Does nothing under a sanitizer.
void install_crash_reporter();

/// Logs at most once per `period_s` per instance, and says how many were suppressed.
class RateLimitedLog {
 public:
  explicit RateLimitedLog(double period_s = 1.0) : period_ns_(static_cast<std::int64_t>(period_s * 1e9)) {}
  template <class... Args>
  void warn(spdlog::logger& log, spdlog::format_string_t<Args...> fmt, Args&&... args) {
    const std::int64_t now = std::chrono::duration_cast<std::chrono::nanoseconds>(
                                 std::chrono::steady_clock::now().time_since_epoch()).count();
    if (now - last_ns_ < period_ns_) {
      ++suppressed_;
      return;
    }
    last_ns_ = now;
    if (suppressed_ > 0) log.warn("({} similar messages suppressed)", suppressed_);
    suppressed_ = 0;
    log.warn(fmt, std::forward<Args>(args)...);
  }

 private:
  std::int64_t period_ns_;
  std::int64_t last_ns_ = -(1LL << 62);
  std::uint64_t suppressed_ = 0;
};

}  // namespace edgefly::app
