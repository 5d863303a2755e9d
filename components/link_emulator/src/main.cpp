// edgefly-link-emulator: forwards one vehicle's robot<->edge topics between two DDS domains through
// an emulated WiFi link (delay distribution, jitter, loss, bursts, scheduled outages), and measures
// its own added latency (how late each sample leaves compared with its scheduled delivery time).
#include "edgefly/common/app.hpp"
#include "edgefly/common/clock.hpp"
#include "edgefly/link_emulator/link_model.hpp"

#include <edgefly/msg/LoopTimingPubSubTypes.h>
#include <edgefly/msg/MpcCommandPubSubTypes.h>
#include <edgefly/msg/MpcDiagnosticsPubSubTypes.h>
#include <nav_msgs/msg/OdometryPubSubTypes.h>
#include <trajectory_msgs/msg/MultiDOFJointTrajectoryPubSubTypes.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <condition_variable>
#include <filesystem>
#include <fstream>
#include <functional>
#include <mutex>
#include <string>
#include <vector>
#include <queue>
#include <thread>

namespace edgefly::link_emulator {
namespace {

struct Config {
  int robot_domain_id = 0;   // domain of the robot-side components
  int edge_domain_id = 1;    // domain of the edge-side MPC
  int seed = 1;
  std::string output_json;   // "" = none; else the realized delays per topic, written at the end
  DirectionParams uplink;    // robot -> edge (odometry, reference, loop timing)
  DirectionParams downlink;  // edge -> robot (MPC command, diagnostics)
  Config() {
    // The paper's measured means over WiFi (Docker architecture): 14.2 ms up, 17.6 ms down.
    uplink.delay_ms = 14.2;
    uplink.jitter_ms = 3.0;
    downlink.delay_ms = 17.6;
    downlink.jitter_ms = 3.0;
  }
  void bind(params::Table& t) {
    t.add("robot_domain_id", &robot_domain_id, "DDS domain of the robot side", 0, 232);
    t.add("edge_domain_id", &edge_domain_id, "DDS domain of the edge side", 0, 232);
    t.add("seed", &seed, "random seed of loss and jitter", 0, 1 << 30);
    t.add("output_json", &output_json,
          "write the link's realized one-way delay per topic (scheduled minus arrival, mean / median / p99) "
          "here at the end; empty = only the log");
    uplink.bind(t, "uplink");
    downlink.bind(t, "downlink");
    t.rule([this]() -> std::optional<std::string> {
      if (robot_domain_id == edge_domain_id)
        return "edge_domain_id: equals robot_domain_id (" + std::to_string(robot_domain_id) +
               "); the emulator bridges two different domains (e.g. robot 0, edge 1)";
      return std::nullopt;
    });
  }
};

/// Delivers queued samples at their scheduled times from one thread per direction.
class Scheduler {
 public:
  Scheduler(metrics::Histogram& lateness_us) : lateness_us_(lateness_us), thread_([this] { loop(); }) {}
  ~Scheduler() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    cv_.notify_all();
    thread_.join();
  }
  void push(TimeNs deliver_ns, std::function<void()> send) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      queue_.push({deliver_ns, seq_++, std::move(send)});
    }
    cv_.notify_all();
  }
  std::vector<double> lateness_samples_us() {
    std::lock_guard<std::mutex> lock(mutex_);
    return lateness_;
  }

 private:
  struct Item {
    TimeNs at;
    std::uint64_t seq;
    std::function<void()> send;
    bool operator>(const Item& o) const { return at != o.at ? at > o.at : seq > o.seq; }
  };
  void loop() {
    std::unique_lock<std::mutex> lock(mutex_);
    while (!stop_) {
      if (queue_.empty()) {
        cv_.wait(lock);
        continue;
      }
      const TimeNs at = queue_.top().at;
      const TimeNs now = now_mono_ns();
      if (now < at) {
        // Sleep on the monotonic clock; a new earlier item wakes us via cv.
        cv_.wait_for(lock, std::chrono::nanoseconds(at - now));
        continue;
      }
      Item item = queue_.top();
      queue_.pop();
      lock.unlock();
      item.send();
      const double late_us = ns_to_s(now_mono_ns() - item.at) * 1e6;
      lateness_us_.observe(late_us);
      lock.lock();
      if (lateness_.size() < 2'000'000) lateness_.push_back(late_us);
    }
  }
  metrics::Histogram& lateness_us_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> queue_;
  std::uint64_t seq_ = 0;
  bool stop_ = false;
  std::vector<double> lateness_;
  std::thread thread_;
};

/// The delays the link really imposed on one topic's samples (scheduled delivery minus arrival at the
/// emulator): with preserve_order a sample also waits for earlier ones of its direction, so the mean
/// exceeds the configured delay when samples are denser than the jitter. Bounded like the lateness.
struct RealizedDelays {
  std::mutex mutex;
  std::vector<double> ms;
  void add(double d_ms) {
    std::lock_guard<std::mutex> lock(mutex);
    if (ms.size() < 2'000'000) ms.push_back(d_ms);
  }
  nlohmann::json summary() {
    std::lock_guard<std::mutex> lock(mutex);
    if (ms.empty()) return {{"count", 0}};
    std::vector<double> v = ms;
    std::sort(v.begin(), v.end());
    double sum = 0.0;
    for (double d : v) sum += d;
    return {{"count", v.size()}, {"mean_ms", sum / static_cast<double>(v.size())}, {"median_ms", v[v.size() / 2]},
            {"p99_ms", v[std::min(v.size() - 1, v.size() * 99 / 100)]}};
  }
};

struct Forwarder {
  explicit Forwarder(std::string topic_name, std::string direction)
      : name(std::move(topic_name)), dir(std::move(direction)) {}
  virtual ~Forwarder() = default;
  std::string name, dir;
  RealizedDelays realized;
};

template <class Msg, class PubSub>
struct TypedForwarder : Forwarder {
  TypedForwarder(dds::Participant& from, dds::Participant& to, const std::string& topic, const dds::Qos& qos,
                 LinkModel& link, std::mutex& link_mutex, Scheduler& scheduler, TimeNs start_ns,
                 metrics::Counter& lost, metrics::Counter& passed, const std::string& name, const std::string& dir)
      : Forwarder(name, dir),
        writer(to, topic, qos),
        reader(from, topic, qos, [&, start_ns](const Msg& m, const dds::SampleMeta&) {
          const TimeNs now = now_mono_ns();
          std::optional<TimeNs> at;
          {
            std::lock_guard<std::mutex> lock(link_mutex);
            at = link.schedule(now, ns_to_s(now - start_ns));
          }
          if (!at) {
            lost.inc();
            return;
          }
          passed.inc();
          realized.add(ns_to_s(*at - now) * 1e3);
          scheduler.push(*at, [this, copy = m]() { writer.write(copy); });
        }) {}
  dds::Writer<Msg, PubSub> writer;
  dds::Reader<Msg, PubSub> reader;
};

void run(app::Context& ctx, const Config& config) {
  dds::ParticipantOptions robot_opts = ctx.options().dds, edge_opts = ctx.options().dds;
  robot_opts.domain_id = config.robot_domain_id;
  edge_opts.domain_id = config.edge_domain_id;
  dds::Participant robot(robot_opts, "link_emulator_robot");
  dds::Participant edge(edge_opts, "link_emulator_edge");
  const TimeNs start = now_mono_ns();
  LinkModel up(config.uplink, config.seed), down(config.downlink, config.seed + 1);
  std::mutex up_mutex, down_mutex;
  auto& m = ctx.metrics();
  const std::vector<double> bounds{10, 20, 50, 100, 200, 500, 1000, 2000, 5000};
  Scheduler up_sched(m.histogram("edgefly_link_lateness_us", "delivery later than scheduled", bounds, "dir=\"up\""));
  Scheduler down_sched(m.histogram("edgefly_link_lateness_us", "delivery later than scheduled", bounds, "dir=\"down\""));
  auto& up_lost = m.counter("edgefly_link_lost_total", "samples dropped by the emulated link", "dir=\"up\"");
  auto& up_pass = m.counter("edgefly_link_forwarded_total", "samples forwarded", "dir=\"up\"");
  auto& dn_lost = m.counter("edgefly_link_lost_total", "samples dropped by the emulated link", "dir=\"down\"");
  auto& dn_pass = m.counter("edgefly_link_forwarded_total", "samples forwarded", "dir=\"down\"");

  std::vector<std::unique_ptr<Forwarder>> fw;
  fw.push_back(std::make_unique<TypedForwarder<nav_msgs::msg::Odometry, nav_msgs::msg::OdometryPubSubType>>(
      robot, edge, ctx.topic("odometry"), dds::Qos::state(), up, up_mutex, up_sched, start, up_lost, up_pass, "odometry", "up"));
  fw.push_back(std::make_unique<TypedForwarder<trajectory_msgs::msg::MultiDOFJointTrajectory,
                                               trajectory_msgs::msg::MultiDOFJointTrajectoryPubSubType>>(
      robot, edge, ctx.topic("reference"), dds::Qos::state(), up, up_mutex, up_sched, start, up_lost, up_pass, "reference", "up"));
  fw.push_back(std::make_unique<TypedForwarder<edgefly::msg::LoopTiming, edgefly::msg::LoopTimingPubSubType>>(
      robot, edge, ctx.topic("relay/loop_timing"), dds::Qos::stream(50), up, up_mutex, up_sched, start, up_lost, up_pass, "relay/loop_timing", "up"));
  fw.push_back(std::make_unique<TypedForwarder<edgefly::msg::MpcCommand, edgefly::msg::MpcCommandPubSubType>>(
      edge, robot, ctx.topic("mpc/command"), dds::Qos::command(), down, down_mutex, down_sched, start, dn_lost, dn_pass, "mpc/command", "down"));
  fw.push_back(std::make_unique<TypedForwarder<edgefly::msg::MpcDiagnostics, edgefly::msg::MpcDiagnosticsPubSubType>>(
      edge, robot, ctx.topic("mpc/diagnostics"), dds::Qos::stream(50), down, down_mutex, down_sched, start, dn_lost,
      dn_pass, "mpc/diagnostics", "down"));
  ctx.serve_http([] { return metrics::Health{}; });
  ctx.log().info("link up: robot domain {} <-> edge domain {}; up {} ms ± {} ({}), loss {} %; down {} ms ± {} ({}), loss {} %",
                 config.robot_domain_id, config.edge_domain_id, config.uplink.delay_ms, config.uplink.jitter_ms,
                 config.uplink.distribution, config.uplink.loss_pct, config.downlink.delay_ms,
                 config.downlink.jitter_ms, config.downlink.distribution, config.downlink.loss_pct);
  ctx.wait_for_shutdown();
  for (auto* s : {&up_sched, &down_sched}) {
    auto v = s->lateness_samples_us();
    std::sort(v.begin(), v.end());
    if (v.empty()) continue;
    ctx.log().info("{}: {} samples, lateness median {:.0f} us, p99 {:.0f} us, max {:.0f} us (the emulator's own added latency)",
                   s == &up_sched ? "uplink" : "downlink", v.size(), v[v.size() / 2],
                   v[std::min(v.size() - 1, v.size() * 99 / 100)], v.back());
  }
  nlohmann::json out = {{"uplink", {{"configured_delay_ms", config.uplink.delay_ms}}},
                        {"downlink", {{"configured_delay_ms", config.downlink.delay_ms}}}};
  for (auto& f : fw) {
    const auto sum = f->realized.summary();
    out[f->dir == "up" ? "uplink" : "downlink"]["topics"][f->name] = sum;
    if (sum.contains("mean_ms"))
      ctx.log().info("{} {}: realized link delay mean {:.2f} ms, median {:.2f}, p99 {:.2f} ({} samples)", f->dir, f->name,
                     sum["mean_ms"].get<double>(), sum["median_ms"].get<double>(), sum["p99_ms"].get<double>(),
                     sum["count"].get<std::size_t>());
  }
  if (!config.output_json.empty()) {
    const std::filesystem::path path(config.output_json);
    std::error_code ec;
    if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path(), ec);
    std::ofstream f(path);
    if (f << out.dump(2) << "\n")
      ctx.log().info("wrote {}", config.output_json);
    else
      ctx.log().error("output_json: cannot write {} (is the folder writable?)", config.output_json);
  }
  ctx.log().info("lost: up {} of {}, down {} of {}", up_lost.value(), up_lost.value() + up_pass.value(), dn_lost.value(),
                 dn_lost.value() + dn_pass.value());
}

}  // namespace
}  // namespace edgefly::link_emulator

int main(int argc, char** argv) {
  edgefly::link_emulator::Config config;
  return edgefly::app::run(
      argc, argv,
      {"edgefly-link-emulator", "Emulated WiFi between the robot's and the edge's DDS domains", "link_emulator"},
      [&](edgefly::params::Table& t, CLI::App&) { config.bind(t); },
      [&](edgefly::app::Context& ctx) { edgefly::link_emulator::run(ctx, config); });
}
