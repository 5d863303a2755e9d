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
  /// upper_bounds: finite and strictly increasing (else std::invalid_argument); +Inf is implicit.
  explicit Histogram(std::vector<double> upper_bounds);
  /// Counts v in the first bucket whose bound is >= v. NaN is refused (counted in nan_refused()).
  void observe(double v);
  std::string render(const std::string& name, const std::string& labels) const;
  std::uint64_t nan_refused() const { return nan_.load(std::memory_order_relaxed); }

 private:
  std::vector<double> bounds_;
  std::unique_ptr<std::atomic<std::uint64_t>[]> counts_;
  std::atomic<std::uint64_t> count_{0};
  std::atomic<double> sum_{0.0};
  std::atomic<std::uint64_t> nan_{0};
};

/// A sample value as the text format writes it: shortest round-trip decimal, NaN, +Inf, -Inf.
std::string format_value(double v);
/// A label value with backslash, double quote and line feed escaped (the text format's rule).
std::string escape_label_value(const std::string& value);
/// name="value", the value escaped: build a series' labels with it.
std::string label(const std::string& name, const std::string& value);

/// Owns every metric of a process; metrics live as long as the registry (stable addresses).
class Registry {
 public:
  /// const_labels go on every series, e.g. {{"vehicle","uav1"},{"component","mpc"}} (values escaped).
  /// `labels` of a metric are written as given: build them with label(). One name has one type
  /// (std::logic_error otherwise); render() writes each name's series together under one HELP/TYPE.
  explicit Registry(std::vector<std::pair<std::string, std::string>> const_labels = {});
  ~Registry();

  Counter& counter(const std::string& name, const std::string& help, const std::string& labels = "");
  Gauge& gauge(const std::string& name, const std::string& help, const std::string& labels = "");
  Histogram& histogram(const std::string& name, const std::string& help, std::vector<double> bounds,
                       const std::string& labels = "");
  std::string render() const;

 private:
  struct Entry;
  void check_type(const std::string& name, const std::string& type) const;  // mutex_ held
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
