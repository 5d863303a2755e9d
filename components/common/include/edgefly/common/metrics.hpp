// Process metrics in the Prometheus text format, and the small HTTP endpoint serving them with
// /healthz. Updating a metric is a relaxed atomic operation: safe on the control loop's hot path.
#pragma once

#include <atomic>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace edgefly::metrics {

class Counter {
 public:
  void inc(std::uint64_t n = 1) { v_.fetch_add(n, std::memory_order_relaxed); }
  std::uint64_t value() const { return v_.load(std::memory_order_relaxed); }

 private:
  std::atomic<std::uint64_t> v_{0};
};

class Gauge {
 public:
  void set(double v) { v_.store(v, std::memory_order_relaxed); }
  double value() const { return v_.load(std::memory_order_relaxed); }

 private:
  std::atomic<double> v_{0.0};
};

/// Cumulative histogram with fixed bucket upper bounds (seconds, milliseconds, ... as named).
class Histogram {
 public:
  explicit Histogram(std::vector<double> upper_bounds);
  void observe(double v);
  std::string render(const std::string& name, const std::string& labels) const;

 private:
  std::vector<double> bounds_;
  std::unique_ptr<std::atomic<std::uint64_t>[]> counts_;
  std::atomic<std::uint64_t> count_{0};
  std::atomic<double> sum_{0.0};
};

/// Owns every metric of a process; metrics live as long as the registry (stable addresses).
class Registry {
 public:
  /// const_labels go on every series, e.g. {{"vehicle","uav1"},{"component","mpc"}}.
  explicit Registry(std::vector<std::pair<std::string, std::string>> const_labels = {});
  ~Registry();

  Counter& counter(const std::string& name, const std::string& help, const std::string& labels = "");
  Gauge& gauge(const std::string& name, const std::string& help, const std::string& labels = "");
  Histogram& histogram(const std::string& name, const std::string& help, std::vector<double> bounds,
                       const std::string& labels = "");
  std::string render() const;

 private:
  struct Entry;
  std::string const_labels_;
  mutable std::mutex mutex_;
  std::vector<std::unique_ptr<Entry>> entries_;
};

/// Liveness as the component defines it: healthy, and a reason when not.
struct Health {
  bool healthy = true;
  std::string detail = "ok";
};

/// Serves GET /healthz (200 or 503 with the detail) and GET /metrics on a background thread.
/// Port 0 disables the server.
class HttpEndpoint {
 public:
  HttpEndpoint(const std::string& bind_address, int port, const Registry& registry,
               std::function<Health()> health);
  ~HttpEndpoint();
  HttpEndpoint(const HttpEndpoint&) = delete;
  HttpEndpoint& operator=(const HttpEndpoint&) = delete;
  int port() const { return port_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  int port_ = 0;
};

}  // namespace edgefly::metrics
