#include "edgefly/common/metrics.hpp"

#include <httplib.h>

#include <sstream>
#include <stdexcept>
#include <thread>

namespace edgefly::metrics {

Histogram::Histogram(std::vector<double> upper_bounds)
    : bounds_(std::move(upper_bounds)), counts_(new std::atomic<std::uint64_t>[bounds_.size() + 1]) {
  for (std::size_t i = 0; i <= bounds_.size(); ++i) counts_[i].store(0);
}

void Histogram::observe(double v) {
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
    o << name << "_bucket{" << labels << sep << "le=\"" << bounds_[i] << "\"} " << cum << "\n";
  }
  cum += counts_[bounds_.size()].load(std::memory_order_relaxed);
  o << name << "_bucket{" << labels << sep << "le=\"+Inf\"} " << cum << "\n";
  o << name << "_sum{" << labels << "} " << sum_.load() << "\n";
  o << name << "_count{" << labels << "} " << count_.load() << "\n";
  return o.str();
}

struct Registry::Entry {
  std::string name, help, type, labels;
  std::unique_ptr<Counter> counter;
  std::unique_ptr<Gauge> gauge;
  std::unique_ptr<Histogram> histogram;
};

Registry::Registry(std::vector<std::pair<std::string, std::string>> const_labels) {
  for (const auto& [k, v] : const_labels) const_labels_ += (const_labels_.empty() ? "" : ",") + k + "=\"" + v + "\"";
}

Registry::~Registry() = default;

namespace {
std::string merge(const std::string& a, const std::string& b) {
  if (a.empty()) return b;
  if (b.empty()) return a;
  return a + "," + b;
}
}  // namespace

Counter& Registry::counter(const std::string& name, const std::string& help, const std::string& labels) {
  std::lock_guard<std::mutex> lock(mutex_);
  entries_.push_back(std::make_unique<Entry>(Entry{name, help, "counter", merge(const_labels_, labels), std::make_unique<Counter>(), nullptr, nullptr}));
  return *entries_.back()->counter;
}

Gauge& Registry::gauge(const std::string& name, const std::string& help, const std::string& labels) {
  std::lock_guard<std::mutex> lock(mutex_);
  entries_.push_back(std::make_unique<Entry>(Entry{name, help, "gauge", merge(const_labels_, labels), nullptr, std::make_unique<Gauge>(), nullptr}));
  return *entries_.back()->gauge;
}

Histogram& Registry::histogram(const std::string& name, const std::string& help, std::vector<double> bounds,
                               const std::string& labels) {
  std::lock_guard<std::mutex> lock(mutex_);
  entries_.push_back(std::make_unique<Entry>(Entry{name, help, "histogram", merge(const_labels_, labels), nullptr, nullptr,
                      std::make_unique<Histogram>(std::move(bounds))}));
  return *entries_.back()->histogram;
}

std::string Registry::render() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::ostringstream o;
  // One HELP/TYPE block per name with all its series, in the order names first appear: a process
  // that registers per vehicle (the fleets) interleaves families, and the text format allows each
  // name's block once.
  std::vector<bool> done(entries_.size(), false);
  for (std::size_t i = 0; i < entries_.size(); ++i) {
    if (done[i]) continue;
    const Entry& first = *entries_[i];
    o << "# HELP " << first.name << " " << first.help << "\n# TYPE " << first.name << " " << first.type << "\n";
    for (std::size_t j = i; j < entries_.size(); ++j) {
      const Entry& e = *entries_[j];
      if (done[j] || e.name != first.name) continue;
      done[j] = true;
      if (e.counter) o << e.name << "{" << e.labels << "} " << e.counter->value() << "\n";
      if (e.gauge) o << e.name << "{" << e.labels << "} " << e.gauge->value() << "\n";
      if (e.histogram) o << e.histogram->render(e.name, e.labels);
    }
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
