// The relay node (see relay_node.hpp): the DDS readers and writers, metrics and logs around one
// RelayCycle. Every reader callback and the tick take one mutex, so the relay core sees one event at
// a time.
#include "relay_node.hpp"

#include "edgefly/command_relay/relay_cycle.hpp"
#include "edgefly/common/clock.hpp"
#include "edgefly/common/convert.hpp"
#include "edgefly/common/message_io.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <mutex>
#include <string>

namespace edgefly::relay {

void NodeConfig::bind(params::Table& t) {
  relay::bind(t, relay);
  t.add("rate_hz", &rate_hz, "attitude-thrust output rate to the vehicle", 10.0, 1000.0);
  t.add("status_rate_hz", &status_rate_hz, "relay/status publish rate", 0.5, 200.0);
  t.add("exclusive_ownership", &exclusive_ownership,
        "hot standby: EXCLUSIVE ownership on the command topic (the strongest live MPC replica is played)");
  t.add("command_deadline_s", &command_deadline_s,
        "with exclusive ownership: DEADLINE of the command reader; a silent replica loses ownership after it", 0.005, 1.0);
  t.add("odom_max_position_m", &odom_max_position_m,
        "odometry with |x|, |y| or |z| above this is refused as fallback input (counted)", 1.0, 1e9);
  t.add("odom_max_speed_mps", &odom_max_speed_mps, "odometry with |v_W| above this is refused (counted)", 0.1, 1e6);
  t.add("no_writer_warn_s", &no_writer_warn_s,
        "warn when no MPC command writer has matched for this long (QoS mismatch, e.g. exclusive_ownership on one side only)",
        0.5, 3600.0);
}

namespace {
// One series per controller ever played (1 = active). Only accepted commands name a controller, so
// a rogue writer cannot grow this; the cap is a second guard.
constexpr std::size_t kMaxControllerSeries = 16;
}  // namespace

struct RelayNode::Impl {
  Impl(app::Context& c, const NodeConfig& cfg);

  void on_command(const edgefly::msg::MpcCommand& m);
  void on_odometry(const nav_msgs::msg::Odometry& m);
  void on_reference(const trajectory_msgs::msg::MultiDOFJointTrajectory& m);
  void on_deadline_missed();
  void set_active(const std::string& id);
  void tick();

  app::Context& ctx;
  const NodeConfig config;
  RelayCycle cycle;  // the relay core and its message conversions
  Relay& relay;
  std::mutex mutex;

  metrics::Counter& m_accepted;
  std::array<metrics::Counter*, kRejectReasons> m_rejected{};
  metrics::Gauge& m_state;
  metrics::Gauge& m_switches;
  metrics::Counter& m_deadline_missed;
  metrics::Gauge& m_writers_matched;
  metrics::Gauge& m_odom_rejected;
  metrics::Counter& m_odom_range;
  metrics::Histogram& m_rtt;
  std::map<std::string, metrics::Gauge*> m_active;
  app::RateLimitedLog deadline_log{1.0};
  app::RateLimitedLog reject_log{1.0};

  ReferencePreview preview;  // the reference listener's scratch, reused (no allocation per message)
  long tick_count = 0;
  int status_every = 1;
  RelayState last_state = RelayState::kWait;
  std::string last_controller;
  TimeNs unmatched_since_ns = now_mono_ns();
  bool warned_unmatched = false;

  // Writers, then readers last: the readers' callbacks use everything above, and members are
  // destroyed in reverse order, so no callback outlives what it touches.
  dds::AttitudeWriter out_writer;
  dds::RelayStatusWriter status_writer;
  dds::LoopTimingWriter timing_writer;
  // The MPC reads both: written off the relay's cycle (and off its mutex), so that a first send to
  // a restarted MPC, which can wait in Fast DDS for a third of a second, never stops the relay.
  dds::OffThreadWriter<edgefly::msg::RelayStatus, edgefly::msg::RelayStatusPubSubType> status_post;
  dds::OffThreadWriter<edgefly::msg::LoopTiming, edgefly::msg::LoopTimingPubSubType> timing_post;
  std::unique_ptr<dds::MpcCommandReader> cmd_reader;
  std::unique_ptr<dds::OdometryReader> odom_reader;
  std::unique_ptr<dds::ReferenceReader> ref_reader;
};

RelayNode::Impl::Impl(app::Context& c, const NodeConfig& cfg)
    : ctx(c),
      config(cfg),
      cycle(cfg.relay, host_id()),
      relay(cycle.relay()),
      m_accepted(c.metrics().counter("edgefly_relay_commands_accepted_total", "commands accepted")),
      m_state(c.metrics().gauge("edgefly_relay_state", wire::kRelayStateLegend)),
      m_switches(c.metrics().gauge("edgefly_relay_controller_switches", "changes of the active controller (failovers)")),
      m_deadline_missed(c.metrics().counter("edgefly_relay_command_deadline_missed_total",
                                            "command DEADLINE missed (exclusive ownership: the owner fell silent)")),
      m_writers_matched(c.metrics().gauge("edgefly_relay_command_writers_matched", "MPC command writers matched")),
      m_odom_rejected(c.metrics().gauge("edgefly_relay_odom_rejected", "odometry samples refused (all reasons)")),
      m_odom_range(c.metrics().counter("edgefly_relay_odom_rejected_range_total",
                                       "odometry refused as implausible (odom_max_position_m, odom_max_speed_mps)")),
      m_rtt(c.metrics().histogram("edgefly_relay_rtt_ms", "odometry stamp to command arrival, robot clock",
                                  {1, 2, 5, 10, 20, 30, 50, 75, 100, 200})),
      status_every(std::max(1, static_cast<int>(cfg.rate_hz / cfg.status_rate_hz))),
      out_writer(c.participant(), c.topic("command/roll_pitch_yawrate_thrust"), dds::Qos::state()),
      status_writer(c.participant(), c.topic("relay/status"), dds::Qos::status()),
      timing_writer(c.participant(), c.topic("relay/loop_timing"), dds::Qos::stream(50)),
      status_post(status_writer, 4),
      timing_post(timing_writer, 64) {
  for (int r = 0; r < kRejectReasons; ++r)
    m_rejected[static_cast<std::size_t>(r)] =
        &ctx.metrics().counter("edgefly_relay_commands_rejected_total", "commands rejected",
                               std::string("reason=\"") + to_string(static_cast<RejectReason>(r)) + "\"");
  preview.samples.reserve(1024);

  auto& p = ctx.participant();
  // Best-effort, or reliable under hot standby: the same choice as the MPC's writer (a reliable
  // reader does not match a best-effort writer; the no-writer warning in tick() names the key).
  const dds::Qos cq =
      config.exclusive_ownership ? dds::Qos::command_standby(config.command_deadline_s) : dds::Qos::command();
  dds::ReaderEvents cmd_events;
  cmd_events.on_deadline_missed = [this] { on_deadline_missed(); };
  // Replicas joining and leaving (a dead one leaves at its participant lease, not at once).
  cmd_events.on_matched = [this](int matched, int was) {
    m_writers_matched.set(matched);
    ctx.log().info("MPC command writers matched: {} (was {})", matched, was);
  };
  cmd_reader = std::make_unique<dds::MpcCommandReader>(
      p, ctx.topic("mpc/command"), cq,
      [this](const edgefly::msg::MpcCommand& m, const dds::SampleMeta&) { on_command(m); }, cmd_events);
  odom_reader = std::make_unique<dds::OdometryReader>(
      p, ctx.topic("odometry"), dds::Qos::state(),
      [this](const nav_msgs::msg::Odometry& m, const dds::SampleMeta&) { on_odometry(m); });
  ref_reader = std::make_unique<dds::ReferenceReader>(
      p, ctx.topic("reference"), dds::Qos::state(),
      [this](const trajectory_msgs::msg::MultiDOFJointTrajectory& m, const dds::SampleMeta&) { on_reference(m); });
  ctx.serve_http([this] {
    std::lock_guard<std::mutex> lock(mutex);
    return metrics::Health{true, to_string(relay.state())};
  });
}

void RelayNode::Impl::on_command(const edgefly::msg::MpcCommand& m) {
  // The time is read under the lock, here and in the tick: the relay then never sees a tick
  // earlier than a command it has already accepted. Read before the lock, a tick could be
  // judged at a time before the plan it had just been handed (plan start within the early
  // tolerance of the command's time but not of the tick's): NOMINAL -> FALLBACK -> NOMINAL
  // within a millisecond, seen at start-up on a loaded host.
  std::lock_guard<std::mutex> lock(mutex);
  const TimeNs now = now_wall_ns();
  const CommandResult& r = cycle.on_command(m, now);
  if (r.verdict.accepted()) {
    m_accepted.inc();
  } else {
    m_rejected[static_cast<std::size_t>(*r.verdict.reason)]->inc();
    reject_log.warn(ctx.log(), "command {}#{} rejected: {} ({})", cycle.command().controller_id, cycle.command().seq,
                    to_string(*r.verdict.reason), r.verdict.detail);
  }
  if (r.timed) {
    m_rtt.observe(r.timing.rtt_ms);
    timing_post.post(cycle.timing_msg());
  }
}

void RelayNode::Impl::on_odometry(const nav_msgs::msg::Odometry& m) {
  OdometrySample s;
  bool ok = convert::from_msg(m, s);
  if (ok && !odometry_plausible(s, config.odom_max_position_m, config.odom_max_speed_mps)) {
    m_odom_range.inc();
    ok = false;  // finite but implausible: handed on as non-finite so the relay counts it
  }
  std::lock_guard<std::mutex> lock(mutex);
  if (ok) relay.on_odometry(s, now_wall_ns());
  else relay.on_odometry(OdometrySample{s.stamp_ns, Eigen::Vector3d::Constant(NAN), s.v_W, s.q_W_B, s.w_B},
                         now_wall_ns());  // counted as rejected by the relay
}

void RelayNode::Impl::on_reference(const trajectory_msgs::msg::MultiDOFJointTrajectory& m) {
  if (!convert::from_msg(m, preview)) return;  // preview: this listener's own scratch
  std::lock_guard<std::mutex> lock(mutex);
  relay.on_reference_point(preview.samples.front().p_W, preview.samples.front().yaw_rad);
}

void RelayNode::Impl::on_deadline_missed() {
  m_deadline_missed.inc();
  std::string active;
  {
    std::lock_guard<std::mutex> lock(mutex);
    active = relay.active_controller_id();
  }
  deadline_log.warn(ctx.log(), "no command for {:.0f} ms (deadline) from {}: ownership passes to the next live replica",
                    config.command_deadline_s * 1e3, active.empty() ? "-" : active);
}

void RelayNode::Impl::set_active(const std::string& id) {
  if (id.empty()) return;
  if (m_active.find(id) == m_active.end() && m_active.size() < kMaxControllerSeries)
    m_active[id] = &ctx.metrics().gauge("edgefly_relay_active_controller", "1 for the controller whose plan is played",
                                        "controller=\"" + id + "\"");
  for (auto& [name, g] : m_active) g->set(name == id ? 1.0 : 0.0);
}

void RelayNode::Impl::tick() {
  {
    std::lock_guard<std::mutex> lock(mutex);
    const TimeNs now = now_wall_ns();  // under the lock: see on_command
    cycle.tick(now);
    if (relay.state() != last_state) {
      ctx.log().info("state {} -> {}{}", to_string(last_state), to_string(relay.state()),
                     relay.active_controller_id().empty() ? "" : " (controller " + relay.active_controller_id() + ")");
      last_state = relay.state();
    }
    if (relay.active_controller_id() != last_controller) {
      if (!last_controller.empty())
        ctx.log().info("active controller {} -> {} (switch {}, state {})", last_controller, relay.active_controller_id(),
                       relay.controller_switches(), to_string(relay.state()));
      last_controller = relay.active_controller_id();
      set_active(last_controller);
    }
    m_state.set(static_cast<double>(relay.state()));
    m_switches.set(static_cast<double>(relay.controller_switches()));
    m_odom_rejected.set(static_cast<double>(relay.counters().odom_rejected));
    if (tick_count % status_every == 0) status_post.post(cycle.status(now));
  }
  ++tick_count;
  out_writer.write(cycle.attitude_msg());  // only the ticking thread writes it
  // A QoS mismatch (DEADLINE, ownership kind, reliability) fails silently in DDS: say so once.
  if (cmd_reader->matched() > 0) {
    unmatched_since_ns = now_mono_ns();
    warned_unmatched = false;
  } else if (!warned_unmatched && ns_to_s(now_mono_ns() - unmatched_since_ns) > config.no_writer_warn_s) {
    ctx.log().warn("no MPC command writer matched on {} for {:.0f} s (is the MPC running? exclusive_ownership must "
                   "be the same on both sides: it also makes the topic reliable; with it, the MPC's "
                   "command_deadline_s must be <= {} s)",
                   ctx.topic("mpc/command"), config.no_writer_warn_s, config.command_deadline_s);
    warned_unmatched = true;
  }
}

RelayNode::RelayNode(app::Context& ctx, const NodeConfig& config) : impl_(std::make_unique<Impl>(ctx, config)) {}

RelayNode::~RelayNode() = default;

void RelayNode::tick() { impl_->tick(); }

void RelayNode::run() {
  auto& ctx = impl_->ctx;
  ctx.log().info("relaying {} -> {} at {} Hz; waiting for {} ...", ctx.topic("mpc/command"),
                 ctx.topic("command/roll_pitch_yawrate_thrust"), impl_->config.rate_hz, ctx.topic("mpc/command"));
  RateLoop loop(impl_->config.rate_hz);
  while (!ctx.shutdown_requested()) {
    loop.wait();
    tick();
  }
}

}  // namespace edgefly::relay
