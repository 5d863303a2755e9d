#include "edgefly/common/metrics.hpp"

#include <httplib.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <map>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace edgefly::metrics {

std::string format_value(double v) {
  if (std::isnan(v)) return "NaN";
  if (std::isinf(v)) return v > 0 ? "+Inf" : "-Inf";
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);  // shortest text that reads back to v
  return std::string(buf, r.ptr);
}

std::string escape_label_value(const std::string& v) {
  std::string out;
  out.reserve(v.size());
  for (char c : v) {
    if (c == '\\') out += "\\\\";
    else if (c == '"') out += "\\\"";
    else if (c == '\n') out += "\\n";
    else out += c;
  }
  return out;
}

std::string label(const std::string& name, const std::string& value) {
  return name + "=\"" + escape_label_value(value) + "\"";
}

namespace {

// HELP text escapes only backslash and line feed (the text format's rule).
std::string escape_help(const std::string& v) {
  std::string out;
  for (char c : v) {
    if (c == '\\') out += "\\\\";
    else if (c == '\n') out += "\\n";
    else out += c;
  }
  return out;
}

// name{labels}, or the bare name when there is no label (the format has no empty braces).
std::string series(const std::string& name, const std::string& labels) {
  return labels.empty() ? name : name + "{" + labels + "}";
}

std::vector<double> checked_bounds(std::vector<double> b) {
  for (std::size_t i = 0; i < b.size(); ++i) {
    if (!std::isfinite(b[i]))
      throw std::invalid_argument("histogram bucket bound " + std::to_string(i) + " is not finite (+Inf is implicit)");
    if (i > 0 && !(b[i] > b[i - 1]))
      throw std::invalid_argument("histogram bucket bounds must increase: " + format_value(b[i - 1]) + " then " +
                                  format_value(b[i]));
  }
  return b;
}

}  // namespace

Histogram::Histogram(std::vector<double> upper_bounds)
    : bounds_(checked_bounds(std::move(upper_bounds))), counts_(new std::atomic<std::uint64_t>[bounds_.size() + 1]) {
  for (std::size_t i = 0; i <= bounds_.size(); ++i) counts_[i].store(0);
}

void Histogram::observe(double v) {
  if (std::isnan(v)) {  // would land in the first bucket and turn _sum into NaN for good
    nan_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  std::size_t i = 0;
  while (i < bounds_.size() && v > bounds_[i]) ++i;
  counts_[i].fetch_add(1, std::memory_order_relaxed);
  count_.fetch_add(1, std::memory_order_relaxed);
  double s = sum_.load(std::memory_order_relaxed);
  while (!sum_.compare_exchange_weak(s, s + v, std::memory_order_relaxed)) {
  }
}

std::string Histogram::render(const std::string& name, const std::string& labels) const {
  std::ostringstream o;
  const std::string sep = labels.empty() ? "" : ",";
  std::uint64_t cum = 0;
  for (std::size_t i = 0; i < bounds_.size(); ++i) {
    cum += counts_[i].load(std::memory_order_relaxed);
    o << name << "_bucket{" << labels << sep << "le=\"" << format_value(bounds_[i]) << "\"} " << cum << "\n";
  }
  cum += counts_[bounds_.size()].load(std::memory_order_relaxed);
  o << name << "_bucket{" << labels << sep << "le=\"+Inf\"} " << cum << "\n";
  o << series(name + "_sum", labels) << " " << format_value(sum_.load()) << "\n";
  o << series(name + "_count", labels) << " " << count_.load() << "\n";
  return o.str();
}

struct Registry::Entry {
  std::string name, help, type, labels;
  std::unique_ptr<Counter> counter;
  std::unique_ptr<Gauge> gauge;
  std::unique_ptr<Histogram> histogram;
};

Registry::Registry(std::vector<std::pair<std::string, std::string>> const_labels) {
  for (const auto& [k, v] : const_labels) const_labels_ += (const_labels_.empty() ? "" : ",") + label(k, v);
}

Registry::~Registry() = default;

namespace {
std::string merge(const std::string& a, const std::string& b) {
  if (a.empty()) return b;
  if (b.empty()) return a;
  return a + "," + b;
}
}  // namespace

void Registry::check_type(const std::string& name, const std::string& type) const {
  for (const auto& e : entries_)
    if (e->name == name && e->type != type)
      throw std::logic_error("metrics: " + name + " registered as a " + e->type + " and as a " + type +
                             " (one name, one type)");
}

Counter& Registry::counter(const std::string& name, const std::string& help, const std::string& labels) {
  std::lock_guard<std::mutex> lock(mutex_);
  check_type(name, "counter");
  entries_.push_back(std::make_unique<Entry>(Entry{name, help, "counter", merge(const_labels_, labels), std::make_unique<Counter>(), nullptr, nullptr}));
  return *entries_.back()->counter;
}

Gauge& Registry::gauge(const std::string& name, const std::string& help, const std::string& labels) {
  std::lock_guard<std::mutex> lock(mutex_);
  check_type(name, "gauge");
  entries_.push_back(std::make_unique<Entry>(Entry{name, help, "gauge", merge(const_labels_, labels), nullptr, std::make_unique<Gauge>(), nullptr}));
  return *entries_.back()->gauge;
}

Histogram& Registry::histogram(const std::string& name, const std::string& help, std::vector<double> bounds,
                               const std::string& labels) {
  std::lock_guard<std::mutex> lock(mutex_);
  check_type(name, "histogram");
  entries_.push_back(std::make_unique<Entry>(Entry{name, help, "histogram", merge(const_labels_, labels), nullptr, nullptr,
                      std::make_unique<Histogram>(std::move(bounds))}));
  return *entries_.back()->histogram;
}

std::string Registry::render() const {
  std::lock_guard<std::mutex> lock(mutex_);
  // One group per metric name, in the order names were first registered: the text format allows one
  // HELP/TYPE per name and all its series together, and callers register per vehicle or per
  // direction (a{v1} b{v1} a{v2}), which rendered in registration order would repeat a's TYPE.
  std::map<std::string, std::size_t> first;
  std::vector<const Entry*> ordered;
  for (const auto& ep : entries_) {
    first.emplace(ep->name, first.size());
    ordered.push_back(ep.get());
  }
  std::stable_sort(ordered.begin(), ordered.end(),
                   [&](const Entry* a, const Entry* b) { return first.at(a->name) < first.at(b->name); });
  std::ostringstream o;
  const std::string* last = nullptr;
  for (const Entry* ep : ordered) {
    const Entry& e = *ep;
    if (!last || e.name != *last) {
      o << "# HELP " << e.name << " " << escape_help(e.help) << "\n# TYPE " << e.name << " " << e.type << "\n";
      last = &e.name;
    }
    if (e.counter) o << series(e.name, e.labels) << " " << e.counter->value() << "\n";
    if (e.gauge) o << series(e.name, e.labels) << " " << format_value(e.gauge->value()) << "\n";
    if (e.histogram) o << e.histogram->render(e.name, e.labels);
  }
  return o.str();
}

struct HttpEndpoint::Impl {
  httplib::Server server;
  std::thread thread;
};

HttpEndpoint::HttpEndpoint(const std::string& bind_address, int port, const Registry& registry,
                           std::function<Health()> health) {
  if (port == 0) return;
  impl_ = std::make_unique<Impl>();
  impl_->server.Get("/healthz", [health](const httplib::Request&, httplib::Response& res) {
    const Health h = health ? health() : Health{};
    res.status = h.healthy ? 200 : 503;
    res.set_content(h.detail + "\n", "text/plain");
  });
  impl_->server.Get("/metrics", [&registry](const httplib::Request&, httplib::Response& res) {
    res.set_content(registry.render(), "text/plain; version=0.0.4");
  });
  if (port < 0) {
    port_ = impl_->server.bind_to_any_port(bind_address);
  } else if (impl_->server.bind_to_port(bind_address, port)) {
    port_ = port;
  }
  if (port_ <= 0)
    throw std::runtime_error("metrics.port: cannot listen on " + bind_address + ":" + std::to_string(port) +
                             " (in use? pick another with --metrics-port, or 0 to disable)");
  impl_->server.new_task_queue = [] { return new httplib::ThreadPool(1); };
  impl_->thread = std::thread([this] { impl_->server.listen_after_bind(); });
}

HttpEndpoint::~HttpEndpoint() {
  if (!impl_) return;
  impl_->server.stop();
  if (impl_->thread.joinable()) impl_->thread.join();
}

}  // namespace edgefly::metrics
