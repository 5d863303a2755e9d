// edgefly-command-relay: the robot-side end of the loop. Takes the edge MPC's plans, validates them
// (stale, out of order, non-finite, out of range, not covering now), plays the buffered plan at the
// robot's current time, runs the failsafe (NOMINAL -> COAST -> FALLBACK -> LAND), and publishes
// mav_msgs/RollPitchYawrateThrust to the vehicle, the relay status and the paper's timing chain.
// Hot standby (docs/resilience.md): with exclusive_ownership the command reader requests a DEADLINE,
// so DDS hands ownership to the next-strongest replica when the playing one falls silent; the switch
// shows in RelayStatus.controller_switches and in /metrics (edgefly_relay_active_controller).
#include "edgefly/command_relay/relay_cycle.hpp"
#include "edgefly/common/app.hpp"
#include "edgefly/common/clock.hpp"
#include "edgefly/common/convert.hpp"
#include "edgefly/common/message_io.hpp"

#include <array>
#include <cmath>
#include <map>
#include <mutex>

namespace edgefly::relay {
namespace {

struct Config {
  Params relay;
  double rate_hz = 100.0;           // output rate to the vehicle
  double status_rate_hz = 20.0;     // relay/status publish rate
  bool exclusive_ownership = false; // hot standby: read the command topic with EXCLUSIVE ownership
  double command_deadline_s = 0.02; // DEADLINE on the command reader with exclusive ownership (failover)
  double odom_max_position_m = 1e4; // |x|,|y|,|z| beyond this: implausible odometry, not used by the hold
  double odom_max_speed_mps = 100.0;// |v_W| beyond this: implausible odometry
  double no_writer_warn_s = 5.0;    // warn when no MPC command writer has matched for this long
  void bind(params::Table& t) {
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
};


void run(app::Context& ctx, const Config& config) {
  RelayCycle cycle(config.relay, host_id());  // the relay core and its message conversions
  Relay& relay = cycle.relay();
  std::mutex mutex;
  auto& met = ctx.metrics();
  auto& m_accepted = met.counter("edgefly_relay_commands_accepted_total", "commands accepted");
  std::array<metrics::Counter*, kRejectReasons> m_rejected{};
  for (int r = 0; r < kRejectReasons; ++r)
    m_rejected[static_cast<std::size_t>(r)] =
        &met.counter("edgefly_relay_commands_rejected_total", "commands rejected",
                     std::string("reason=\"") + to_string(static_cast<RejectReason>(r)) + "\"");
  auto& m_state = met.gauge("edgefly_relay_state", wire::kRelayStateLegend);
  auto& m_switches = met.gauge("edgefly_relay_controller_switches", "changes of the active controller (failovers)");
  auto& m_deadline_missed = met.counter("edgefly_relay_command_deadline_missed_total",
                                        "command DEADLINE missed (exclusive ownership: the owner fell silent)");
  auto& m_writers_matched = met.gauge("edgefly_relay_command_writers_matched", "MPC command writers matched");
  auto& m_odom_rejected = met.gauge("edgefly_relay_odom_rejected", "odometry samples refused (all reasons)");
  auto& m_odom_range = met.counter("edgefly_relay_odom_rejected_range_total",
                                   "odometry refused as implausible (odom_max_position_m, odom_max_speed_mps)");
  // One series per controller ever played (1 = active). Only accepted commands name a controller, so
  // a rogue writer cannot grow this; the cap is a second guard.
  constexpr std::size_t kMaxControllerSeries = 16;
  std::map<std::string, metrics::Gauge*> m_active;
  auto set_active = [&](const std::string& id) {
    if (id.empty()) return;
    if (m_active.find(id) == m_active.end() && m_active.size() < kMaxControllerSeries)
      m_active[id] = &met.gauge("edgefly_relay_active_controller", "1 for the controller whose plan is played",
                                "controller=\"" + id + "\"");
    for (auto& [name, g] : m_active) g->set(name == id ? 1.0 : 0.0);
  };
  app::RateLimitedLog deadline_log{1.0};
  auto& m_rtt = met.histogram("edgefly_relay_rtt_ms", "odometry stamp to command arrival, robot clock",
                              {1, 2, 5, 10, 20, 30, 50, 75, 100, 200});
  app::RateLimitedLog reject_log{1.0};

  auto& p = ctx.participant();
  dds::AttitudeWriter out_writer(p, ctx.topic("command/roll_pitch_yawrate_thrust"), dds::Qos::state());
  dds::RelayStatusWriter status_writer(p, ctx.topic("relay/status"), dds::Qos::status());
  dds::LoopTimingWriter timing_writer(p, ctx.topic("relay/loop_timing"), dds::Qos::stream(50));

  // Best-effort, or reliable under hot standby: the same choice as the MPC's writer (a reliable
  // reader does not match a best-effort writer; the no-writer warning below names the key).
  const dds::Qos cq =
      config.exclusive_ownership ? dds::Qos::command_standby(config.command_deadline_s) : dds::Qos::command();
  dds::ReaderEvents cmd_events;
  cmd_events.on_deadline_missed = [&] {
    m_deadline_missed.inc();
    std::string active;
    {
      std::lock_guard<std::mutex> lock(mutex);
      active = relay.active_controller_id();
    }
    deadline_log.warn(ctx.log(), "no command for {:.0f} ms (deadline) from {}: ownership passes to the next live replica",
                      config.command_deadline_s * 1e3, active.empty() ? "-" : active);
  };
  // Replicas joining and leaving (a dead one leaves at its participant lease, not at once).
  cmd_events.on_matched = [&](int matched, int was) {
    m_writers_matched.set(matched);
    ctx.log().info("MPC command writers matched: {} (was {})", matched, was);
  };
  dds::MpcCommandReader cmd_reader(
      p, ctx.topic("mpc/command"), cq, [&](const edgefly::msg::MpcCommand& m, const dds::SampleMeta&) {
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
          reject_log.warn(ctx.log(), "command {}#{} rejected: {} ({})", cycle.command().controller_id,
                          cycle.command().seq, to_string(*r.verdict.reason), r.verdict.detail);
        }
        if (r.timed) {
          m_rtt.observe(r.timing.rtt_ms);
          timing_writer.write(cycle.timing_msg());
        }
      },
      cmd_events);
  dds::OdometryReader odom_reader(
      p, ctx.topic("odometry"), dds::Qos::state(), [&](const nav_msgs::msg::Odometry& m, const dds::SampleMeta&) {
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
      });
  ReferencePreview preview;  // the reference listener's scratch, reused (no allocation per message)
  preview.samples.reserve(1024);
  dds::ReferenceReader ref_reader(p, ctx.topic("reference"), dds::Qos::state(),
                                  [&](const trajectory_msgs::msg::MultiDOFJointTrajectory& m, const dds::SampleMeta&) {
                                    if (!convert::from_msg(m, preview)) return;
                                    std::lock_guard<std::mutex> lock(mutex);
                                    relay.on_reference_point(preview.samples.front().p_W, preview.samples.front().yaw_rad);
                                  });
  ctx.serve_http([&] {
    std::lock_guard<std::mutex> lock(mutex);
    return metrics::Health{true, to_string(relay.state())};
  });
  ctx.log().info("relaying {} -> {} at {} Hz; waiting for {} ...", ctx.topic("mpc/command"),
                 ctx.topic("command/roll_pitch_yawrate_thrust"), config.rate_hz, ctx.topic("mpc/command"));

  RateLoop loop(config.rate_hz);
  const int status_every = std::max(1, static_cast<int>(config.rate_hz / config.status_rate_hz));
  RelayState last_state = RelayState::kWait;
  std::string last_controller;
  TimeNs unmatched_since_ns = now_mono_ns();
  bool warned_unmatched = false;
  for (long tick = 0; !ctx.shutdown_requested(); ++tick) {
    loop.wait();
    TimeNs now = 0;
    {
      std::lock_guard<std::mutex> lock(mutex);
      now = now_wall_ns();  // under the lock: see the command reader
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
      if (tick % status_every == 0) status_writer.write(cycle.status(now));
    }
    out_writer.write(cycle.attitude_msg());  // only this thread writes it (tick)
    // A QoS mismatch (DEADLINE, ownership kind, reliability) fails silently in DDS: say so once.
    const int writers = cmd_reader.matched();
    if (writers > 0) {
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
}

}  // namespace
}  // namespace edgefly::relay

int main(int argc, char** argv) {
  edgefly::relay::Config config;
  return edgefly::app::run(
      argc, argv,
      {"edgefly-command-relay", "Robot-side relay: plays the edge MPC's plan on the robot clock, with failsafe",
       "command_relay"},
      [&](edgefly::params::Table& t, CLI::App&) { config.bind(t); },
      [&](edgefly::app::Context& ctx) { edgefly::relay::run(ctx, config); });
}
