// edgefly-state-publisher: the simulated vehicle. Runs the URDF-described multirotor in real time
// (paced on the monotonic clock), takes mav_msgs/RollPitchYawrateThrust into its onboard attitude
// controller, and publishes nav_msgs/Odometry stamped with the robot clock (with the configured
// estimate noise; optionally the exact state beside it, for scoring only).
#include "edgefly/common/app.hpp"
#include "edgefly/common/clock.hpp"
#include "edgefly/common/convert.hpp"
#include "edgefly/common/message_io.hpp"
#include "edgefly/state_publisher/vehicle_config.hpp"

#include <memory>
#include <mutex>

namespace edgefly::vehicle {
namespace {

struct Config {
  VehicleConfig vehicle;  // urdf, odometry_rate_hz, urdf.*, sim.* (shared with edgefly-fleet-sim)
  double max_catch_up_s = 1.0;
  std::string frame_id = "world";
  std::string ground_truth_topic;  // "" = none; else the exact state is published here too
  void bind(params::Table& t) {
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
};

void run(app::Context& ctx, const Config& config) {
  const VehicleParams params = load_vehicle_params(ctx.resolve_path(config.vehicle.urdf), config.vehicle.urdf_options);
  Vehicle vehicle(params, config.vehicle.sim);
  std::mutex mutex;
  auto& m = ctx.metrics();
  auto& m_cmds = m.counter("edgefly_vehicle_commands_total", "attitude-thrust commands applied");
  auto& m_rejected = m.counter("edgefly_vehicle_commands_rejected_total", "commands dropped (NaN/Inf or out of range)");
  auto& m_overruns = m.gauge("edgefly_vehicle_overruns", "real-time pacing overruns");
  auto& m_z = m.gauge("edgefly_vehicle_altitude_m", "altitude");
  auto& m_catch_up = m.counter("edgefly_vehicle_catch_up_steps_total",
                               "extra integration steps run after a stall to keep simulated time = real time");
  auto& m_lost_s = m.gauge("edgefly_vehicle_lost_time_s", "stall time beyond max_catch_up_s that was not simulated");
  app::RateLimitedLog warn_log{1.0};
  TimeNs last_cmd_mono = 0;

  auto& p = ctx.participant();
  dds::OdometryWriter odom_writer(p, ctx.topic("odometry"), dds::Qos::state());
  std::unique_ptr<dds::OdometryWriter> truth_writer;
  if (!config.ground_truth_topic.empty())
    truth_writer = std::make_unique<dds::OdometryWriter>(p, ctx.topic(config.ground_truth_topic), dds::Qos::state());
  dds::AttitudeReader cmd_reader(
      p, ctx.topic("command/roll_pitch_yawrate_thrust"), dds::Qos::state(),
      [&](const mav_msgs::msg::RollPitchYawrateThrust& msg, const dds::SampleMeta&) {
        AttitudeThrustCommand cmd;
        const bool finite = convert::from_msg(msg, cmd);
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
      });
  ctx.serve_http([&] {
    std::lock_guard<std::mutex> lock(mutex);
    return metrics::Health{true, vehicle.landed() ? "landed" : "flying"};
  });
  ctx.log().info("{}: {:.3f} kg, {} rotors, max thrust {:.1f} N; publishing {} at {} Hz; waiting for {} ...",
                 params.name, params.mass_kg, params.rotor_count(), params.max_total_thrust_n(), ctx.topic("odometry"),
                 config.vehicle.odometry_rate_hz, ctx.topic("command/roll_pitch_yawrate_thrust"));
  RateLoop loop(config.vehicle.odometry_rate_hz);
  const double dt = 1.0 / config.vehicle.odometry_rate_hz;
  nav_msgs::msg::Odometry msg;
  const std::string child = ctx.ns() + "/base_link";
  bool got_command = false;
  // Simulated time follows the monotonic clock: every tick integrates whatever real time has passed
  // since the last one, in steps of dt (a late tick runs several steps, bounded by max_catch_up_s).
  const TimeNs dt_ns = loop.period_ns();
  const TimeNs max_lag_ns = static_cast<TimeNs>(config.max_catch_up_s * 1e9) + dt_ns;
  TimeNs simulated_to = now_mono_ns();
  double lost_s = 0.0;
  while (!ctx.shutdown_requested()) {
    loop.wait();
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
  ctx.log().info("stopped: {} commands applied, {} rejected, {} pacing overruns ({} catch-up steps, {:.3f} s not simulated)",
                 m_cmds.value(), m_rejected.value(), loop.overruns(), m_catch_up.value(), lost_s);
}

}  // namespace
}  // namespace edgefly::vehicle

int main(int argc, char** argv) {
  edgefly::vehicle::Config config;
  return edgefly::app::run(
      argc, argv,
      {"edgefly-state-publisher", "Simulated multirotor (URDF) publishing odometry, flying attitude-thrust commands",
       "state_publisher"},
      [&](edgefly::params::Table& t, CLI::App&) { config.bind(t); },
      [&](edgefly::app::Context& ctx) { edgefly::vehicle::run(ctx, config); });
}
