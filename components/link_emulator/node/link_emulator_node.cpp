// The link emulator node (see link_emulator_node.hpp): two participants, one forwarder per topic and
// one delivery scheduler per direction.
#include "link_emulator_node.hpp"

#include "edgefly/common/clock.hpp"
#include "edgefly/common/stats.hpp"
#include "edgefly/common/stats_json.hpp"

#include <edgefly/msg/LoopTimingPubSubTypes.h>
#include <edgefly/msg/MpcCommandPubSubTypes.h>
#include <edgefly/msg/MpcDiagnosticsPubSubTypes.h>
#include <edgefly/msg/RelayStatusPubSubTypes.h>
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
#include <queue>
#include <thread>
#include <vector>

namespace edgefly::link_emulator {

NodeConfig::NodeConfig() {
  // The paper's measured means over WiFi (Docker architecture): 14.2 ms up, 17.6 ms down.
  uplink.delay_ms = 14.2;
  uplink.jitter_ms = 3.0;
  downlink.delay_ms = 17.6;
  downlink.jitter_ms = 3.0;
}

void NodeConfig::bind(params::Table& t) {
  t.add("robot_domain_id", &robot_domain_id, "DDS domain of the robot side", 0, 232);
  t.add("edge_domain_id", &edge_domain_id, "DDS domain of the edge side", 0, 232);
  t.add("seed", &seed, "random seed of loss and jitter", 0, 1 << 30);
  t.add("output_json", &output_json,
        "write the link's realized one-way delay per topic (scheduled minus arrival, mean / median / p99) "
        "here at the end; empty = only the log");
  uplink.bind(t, "uplink");
  downlink.bind(t, "downlink");
  outages.bind(t, "outages");
  t.rule([this]() -> std::optional<std::string> {
    if (robot_domain_id == edge_domain_id)
      return "edge_domain_id: equals robot_domain_id (" + std::to_string(robot_domain_id) +
             "); the emulator bridges two different domains (e.g. robot 0, edge 1)";
    return std::nullopt;
  });
}

namespace {

/// Delivers queued samples at their scheduled times from one thread per direction.
class Scheduler {
 public:
  Scheduler(metrics::Histogram& lateness_us) : lateness_us_(lateness_us), thread_([this] { loop(); }) {}
  ~Scheduler() { stop(); }
  /// Ends the delivery thread (pending samples are dropped); idempotent. Call before the forwarders
  /// whose writers the queued items use are destroyed.
  void stop() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    cv_.notify_all();
    if (thread_.joinable()) thread_.join();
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

/// One direction of the link: its model, the scheduler that delivers its samples, its counters.
struct Direction {
  Direction(const char* dir_name, const DirectionParams& params, int seed, const OutageParams& outages,
            std::uint64_t outage_seed, metrics::Registry& m)
      : name(dir_name),
        link(params, seed, outages, outage_seed),
        scheduler(m.histogram("edgefly_link_lateness_us", "delivery later than scheduled",
                              {10, 20, 50, 100, 200, 500, 1000, 2000, 5000}, label())),
        lost(m.counter("edgefly_link_lost_total", "samples dropped by the emulated link", label())),
        passed(m.counter("edgefly_link_forwarded_total", "samples forwarded", label())) {}
  std::string label() const { return "dir=\"" + std::string(name) + "\""; }
  const char* name;  // "up" (robot -> edge) or "down"
  LinkModel link;
  std::mutex link_mutex;
  Scheduler scheduler;
  metrics::Counter& lost;
  metrics::Counter& passed;
};

struct Forwarder {
  Forwarder(std::string topic_name, const Direction& direction) : name(std::move(topic_name)), dir(direction) {}
  virtual ~Forwarder() = default;
  /// The delays the link really imposed on this topic's samples [ms] (scheduled delivery minus
  /// arrival at the emulator): with preserve_order a sample also waits for earlier ones of its
  /// direction, so the mean exceeds the configured delay when samples are denser than the jitter.
  std::vector<double> realized_ms() {
    std::lock_guard<std::mutex> lock(mutex);
    return realized;
  }
  const std::string name;
  const Direction& dir;

 protected:
  std::mutex mutex;
  std::vector<double> realized;  // bounded like the scheduler's lateness samples
};

template <class Msg, class PubSub>
struct TypedForwarder : Forwarder {
  /// Forwards topic `name` (of this vehicle's namespace) from one domain to the other through `d`.
  TypedForwarder(app::Context& ctx, dds::Participant& from, dds::Participant& to, const std::string& name,
                 const dds::Qos& qos, Direction& d, TimeNs start_ns)
      : Forwarder(name, d),
        writer(to, ctx.topic(name), qos),
        reader(from, ctx.topic(name), qos, [this, &d, start_ns](const Msg& m, const dds::SampleMeta&) {
          const TimeNs now = now_mono_ns();
          std::optional<TimeNs> at;
          {
            std::lock_guard<std::mutex> lock(d.link_mutex);
            at = d.link.schedule(now, ns_to_s(now - start_ns));
          }
          if (!at) {
            d.lost.inc();
            return;
          }
          d.passed.inc();
          {
            std::lock_guard<std::mutex> lock(mutex);
            if (realized.size() < 2'000'000) realized.push_back(ns_to_s(*at - now) * 1e3);
          }
          d.scheduler.push(*at, [this, copy = m]() { writer.write(copy); });
        }) {}
  dds::Writer<Msg, PubSub> writer;
  dds::Reader<Msg, PubSub> reader;
};

dds::ParticipantOptions domain_options(const app::Context& ctx, int domain_id) {
  dds::ParticipantOptions o = ctx.options().dds;
  o.domain_id = domain_id;
  return o;
}

}  // namespace

struct LinkEmulatorNode::Impl {
  // One outage timeline for both directions (an outage of a WiFi link cuts both ways); the per-sample
  // draws of the two directions are independent.
  static std::uint64_t outage_seed(const NodeConfig& c) { return static_cast<std::uint64_t>(c.seed) + 1'000'003u; }

  Impl(app::Context& context, const NodeConfig& cfg)
      : ctx(context),
        config(cfg),
        robot(domain_options(ctx, config.robot_domain_id), "link_emulator_robot"),
        edge(domain_options(ctx, config.edge_domain_id), "link_emulator_edge"),
        start(now_mono_ns()),
        up("up", config.uplink, config.seed, config.outages, outage_seed(config), ctx.metrics()),
        down("down", config.downlink, config.seed + 1, config.outages, outage_seed(config), ctx.metrics()) {
    fw.push_back(std::make_unique<TypedForwarder<nav_msgs::msg::Odometry, nav_msgs::msg::OdometryPubSubType>>(
        ctx, robot, edge, "odometry", dds::Qos::state(), up, start));
    fw.push_back(std::make_unique<TypedForwarder<trajectory_msgs::msg::MultiDOFJointTrajectory,
                                                 trajectory_msgs::msg::MultiDOFJointTrajectoryPubSubType>>(
        ctx, robot, edge, "reference", dds::Qos::state(), up, start));
    fw.push_back(std::make_unique<TypedForwarder<edgefly::msg::LoopTiming, edgefly::msg::LoopTimingPubSubType>>(
        ctx, robot, edge, "relay/loop_timing", dds::Qos::stream(50), up, start));
    // The relay's status: what the vehicle flew, for the MPC's delay prediction.
    fw.push_back(std::make_unique<TypedForwarder<edgefly::msg::RelayStatus, edgefly::msg::RelayStatusPubSubType>>(
        ctx, robot, edge, "relay/status", dds::Qos::status(), up, start));
    fw.push_back(std::make_unique<TypedForwarder<edgefly::msg::MpcCommand, edgefly::msg::MpcCommandPubSubType>>(
        ctx, edge, robot, "mpc/command", dds::Qos::command(), down, start));
    fw.push_back(
        std::make_unique<TypedForwarder<edgefly::msg::MpcDiagnostics, edgefly::msg::MpcDiagnosticsPubSubType>>(
            ctx, edge, robot, "mpc/diagnostics", dds::Qos::stream(50), down, start));
  }
  // The queued items write through the forwarders: stop delivering before those are destroyed.
  ~Impl() { stop_delivery(); }
  void stop_delivery() {
    up.scheduler.stop();
    down.scheduler.stop();
  }

  void log_configuration() const {
    const auto log_direction = [&](const char* dir, const DirectionParams& d) {
      ctx.log().info("link {}: {} ms ± {} ({}), spikes {} % Pareto({} ms, {}) <= {} ms, loss {} %, bursts enter {} % "
                     "exit {} %", dir, d.delay_ms, d.jitter_ms, d.distribution, d.tail_pct, d.tail_scale_ms,
                     d.tail_shape, d.tail_max_ms, d.loss_pct, d.burst_enter_pct, d.burst_exit_pct);
    };
    log_direction("up", config.uplink);
    log_direction("down", config.downlink);
    ctx.log().info("link up: robot domain {} <-> edge domain {}; random outages {} per min, {}-{} s; seed {}",
                   config.robot_domain_id, config.edge_domain_id, config.outages.per_min, config.outages.min_s,
                   config.outages.max_s, config.seed);
  }

  /// What the link did (after stop_delivery()): the log lines and output_json.
  void report() {
    for (auto* d : {&up, &down}) {
      const auto late = stats::summarize(d->scheduler.lateness_samples_us());
      if (late.count == 0) continue;
      ctx.log().info("{}link: {} samples, lateness median {:.0f} us, p99 {:.0f} us, max {:.0f} us (the emulator's own "
                     "added latency)", d->name, late.count, late.median, late.p99, late.max);
    }
    nlohmann::json out = {{"uplink", {{"configured_delay_ms", config.uplink.delay_ms}}},
                          {"downlink", {{"configured_delay_ms", config.downlink.delay_ms}}}};
    for (auto* d : {&up, &down}) {
      std::lock_guard<std::mutex> lock(d->link_mutex);
      auto& j = out[std::string(d->name) + "link"];
      j["forwarded"] = d->link.passed();
      j["lost"] = d->link.lost();
      j["lost_in_burst"] = d->link.lost_in_burst();
      j["lost_in_outage"] = d->link.lost_in_outage();
      j["delay_spikes"] = d->link.spikes();
    }
    {
      std::lock_guard<std::mutex> lock(up.link_mutex);  // the uplink's timeline: odometry asks it every 10 ms
      out["random_outages"] = {{"per_min", config.outages.per_min}, {"started", up.link.outages_started()}};
    }
    for (auto& f : fw) {
      const auto realized = stats::summarize(f->realized_ms());
      // [ms]: the delays the link imposed on this topic (stats::to_json's shape, like summary.json).
      out[std::string(f->dir.name) + "link"]["topics"][f->name] = stats::to_json(realized);
      if (realized.count > 0)
        ctx.log().info("{} {}: realized link delay mean {:.2f} ms, median {:.2f}, p99 {:.2f} ({} samples)",
                       f->dir.name, f->name, realized.mean, realized.median, realized.p99, realized.count);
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
    ctx.log().info("lost: up {} of {}, down {} of {}", up.lost.value(), up.lost.value() + up.passed.value(),
                   down.lost.value(), down.lost.value() + down.passed.value());
  }

  app::Context& ctx;
  const NodeConfig config;
  dds::Participant robot;
  dds::Participant edge;
  const TimeNs start;
  Direction up, down;
  std::vector<std::unique_ptr<Forwarder>> fw;  // destroyed before the directions and participants
};

LinkEmulatorNode::LinkEmulatorNode(app::Context& ctx, const NodeConfig& config)
    : impl_(std::make_unique<Impl>(ctx, config)) {}

LinkEmulatorNode::~LinkEmulatorNode() = default;

void LinkEmulatorNode::run() {
  impl_->ctx.serve_http([] { return metrics::Health{}; });
  impl_->log_configuration();
  impl_->ctx.wait_for_shutdown();
  impl_->stop_delivery();
  impl_->report();
}

}  // namespace edgefly::link_emulator
