// The vehicle node (see vehicle_node.hpp).
#include "vehicle_node.hpp"

#include "edgefly/common/clock.hpp"
#include "edgefly/common/convert.hpp"
#include "edgefly/common/message_io.hpp"

#include <cmath>
#include <memory>
#include <mutex>

namespace edgefly::vehicle {

void NodeConfig::bind(params::Table& t) {
  vehicle::bind(t, vehicle);
  t.add("max_catch_up_s", &max_catch_up_s,
        "after a stall of this process (starved of CPU, or blocked in a DDS write) the missed time is simulated, "
        "up to this much: the vehicle keeps flying when its host stalls, as a real one does (0: no catch-up, a stall freezes the vehicle)",
        0.0, 10.0);
  t.add("frame_id", &frame_id, "odometry header.frame_id");
  t.add("ground_truth_topic", &ground_truth_topic,
        "also publish the exact state (no sim.noise) on this topic, e.g. ground_truth/odometry, for scoring (the "
        "recorder's odometry_topic); no controller reads it. Empty = not published");
}

struct VehicleNode::Impl {
  Impl(app::Context& c, const NodeConfig& cfg);
  void on_command(const mav_msgs::msg::RollPitchYawrateThrust& msg);
  void tick();

  app::Context& ctx;
  const NodeConfig config;
  const VehicleParams params;
  Vehicle vehicle;
  std::mutex mutex;
  metrics::Counter& m_cmds;
  metrics::Counter& m_rejected;
  metrics::Gauge& m_overruns;
  metrics::Gauge& m_z;
  metrics::Counter& m_catch_up;
  metrics::Gauge& m_lost_s;
  app::RateLimitedLog warn_log{1.0};
  TimeNs last_cmd_mono = 0;

  RateLoop loop;  // made again when run() starts
  const double dt;
  // Simulated time follows the monotonic clock: every tick integrates whatever real time has passed
  // since the last one, in steps of dt (a late tick runs several steps, bounded by max_catch_up_s).
  const TimeNs dt_ns;
  const TimeNs max_lag_ns;
  TimeNs simulated_to = now_mono_ns();
  double lost_s = 0.0;
  bool got_command = false;
  nav_msgs::msg::Odometry msg;
  const std::string child;

  // Writers, then the reader last (destroyed first: its callback uses the members above).
  dds::OdometryWriter odom_writer;
  std::unique_ptr<dds::OdometryWriter> truth_writer;
  std::unique_ptr<dds::AttitudeReader> cmd_reader;
};

VehicleNode::Impl::Impl(app::Context& c, const NodeConfig& cfg)
    : ctx(c),
      config(cfg),
      params(load_vehicle_params(c.resolve_path(cfg.vehicle.urdf), cfg.vehicle.urdf_options)),
      vehicle(params, cfg.vehicle.sim),
      m_cmds(c.metrics().counter("edgefly_vehicle_commands_total", "attitude-thrust commands applied")),
      m_rejected(c.metrics().counter("edgefly_vehicle_commands_rejected_total", "commands dropped (NaN/Inf or out of range)")),
      m_overruns(c.metrics().gauge("edgefly_vehicle_overruns", "real-time pacing overruns")),
      m_z(c.metrics().gauge("edgefly_vehicle_altitude_m", "altitude")),
      m_catch_up(c.metrics().counter("edgefly_vehicle_catch_up_steps_total",
                                     "extra integration steps run after a stall to keep simulated time = real time")),
      m_lost_s(c.metrics().gauge("edgefly_vehicle_lost_time_s", "stall time beyond max_catch_up_s that was not simulated")),
      loop(cfg.vehicle.odometry_rate_hz),
      dt(1.0 / cfg.vehicle.odometry_rate_hz),
      dt_ns(loop.period_ns()),
      max_lag_ns(static_cast<TimeNs>(cfg.max_catch_up_s * 1e9) + loop.period_ns()),
      child(c.ns() + "/base_link"),
      odom_writer(c.participant(), c.topic("odometry"), dds::Qos::state()) {
  if (!config.ground_truth_topic.empty())
    truth_writer = std::make_unique<dds::OdometryWriter>(ctx.participant(), ctx.topic(config.ground_truth_topic),
                                                         dds::Qos::state());
  cmd_reader = std::make_unique<dds::AttitudeReader>(
      ctx.participant(), ctx.topic("command/roll_pitch_yawrate_thrust"), dds::Qos::state(),
      [this](const mav_msgs::msg::RollPitchYawrateThrust& m, const dds::SampleMeta&) { on_command(m); });
  ctx.serve_http([this] {
    std::lock_guard<std::mutex> lock(mutex);
    return metrics::Health{true, vehicle.landed() ? "landed" : "flying"};
  });
}

void VehicleNode::Impl::on_command(const mav_msgs::msg::RollPitchYawrateThrust& m) {
  AttitudeThrustCommand cmd;
  const bool finite = convert::from_msg(m, cmd);
  std::lock_guard<std::mutex> lock(mutex);
  if (!finite) cmd.thrust_n = std::nan("");  // let the vehicle's validation count it as non-finite
  if (vehicle.apply(cmd)) {
    m_cmds.inc();
    last_cmd_mono = now_mono_ns();
  } else {
    m_rejected.inc();
    warn_log.warn(ctx.log(), "command rejected (non-finite or out of range): thrust {} N roll {} pitch {} yaw rate {}",
                  cmd.thrust_n, cmd.roll_rad, cmd.pitch_rad, cmd.yaw_rate_rad_s);
  }
}

void VehicleNode::Impl::tick() {
  const TimeNs now = now_mono_ns();
  if (now - simulated_to > max_lag_ns) {
    lost_s += ns_to_s(now - simulated_to - max_lag_ns);
    simulated_to = now - max_lag_ns;
  }
  OdometrySample s, truth;
  {
    std::lock_guard<std::mutex> lock(mutex);
    for (int steps = 0; steps == 0 || simulated_to + dt_ns <= now; ++steps) {
      vehicle.advance(dt);
      simulated_to += dt_ns;
      if (steps > 0) m_catch_up.inc();
    }
    s = vehicle.odometry(now_wall_ns());
    truth = vehicle.true_odometry(s.stamp_ns);
    m_z.set(s.p_W.z());
    if (!got_command && last_cmd_mono != 0) {
      got_command = true;
      ctx.log().info("first command received: flying");
    }
  }
  convert::to_msg(s, config.frame_id, child, msg);
  odom_writer.write(msg);
  if (truth_writer) {
    convert::to_msg(truth, config.frame_id, child, msg);
    truth_writer->write(msg);
  }
  m_overruns.set(static_cast<double>(loop.overruns()));
  m_lost_s.set(lost_s);
}

VehicleNode::VehicleNode(app::Context& ctx, const NodeConfig& config) : impl_(std::make_unique<Impl>(ctx, config)) {}

VehicleNode::~VehicleNode() = default;

void VehicleNode::tick() { impl_->tick(); }

void VehicleNode::run() {
  Impl& n = *impl_;
  n.ctx.log().info("{}: {:.3f} kg, {} rotors, max thrust {:.1f} N; publishing {} at {} Hz; waiting for {} ...",
                   n.params.name, n.params.mass_kg, n.params.rotor_count(), n.params.max_total_thrust_n(),
                   n.ctx.topic("odometry"), n.config.vehicle.odometry_rate_hz,
                   n.ctx.topic("command/roll_pitch_yawrate_thrust"));
  n.loop = RateLoop(n.config.vehicle.odometry_rate_hz);  // the first deadline one period from now
  n.simulated_to = now_mono_ns();
  while (!n.ctx.shutdown_requested()) {
    n.loop.wait();
    tick();
  }
  n.ctx.log().info("stopped: {} commands applied, {} rejected, {} pacing overruns ({} catch-up steps, {:.3f} s not simulated)",
                   n.m_cmds.value(), n.m_rejected.value(), n.loop.overruns(), n.m_catch_up.value(), n.lost_s);
}

}  // namespace edgefly::vehicle
