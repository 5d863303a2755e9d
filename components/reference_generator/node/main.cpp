// edgefly-reference-generator: publishes the reference trajectory as a preview of absolute-time
// samples (trajectory_msgs/MultiDOFJointTrajectory) covering at least the MPC horizon, plus the
// current setpoint (geometry_msgs/PoseStamped) for viewers. By default the trajectory clock starts at
// the first odometry, ramping in from where the vehicle is.
#include "edgefly/common/app.hpp"
#include "edgefly/common/clock.hpp"
#include "edgefly/common/convert.hpp"
#include "edgefly/reference_generator/trajectory.hpp"

#include <geometry_msgs/msg/PoseStampedPubSubTypes.h>
#include <nav_msgs/msg/OdometryPubSubTypes.h>
#include <trajectory_msgs/msg/MultiDOFJointTrajectoryPubSubTypes.h>

#include <atomic>
#include <mutex>

namespace edgefly::reference {
namespace {

struct Config {
  Params trajectory;
  double publish_rate_hz = 100.0;
  std::string start_mode = "odometry";  // odometry: start at the vehicle's first odometry; immediate
  double start_delay_s = 0.5;           // hold the start point this long before the ramp
  std::string frame_id = "world";
  void bind(params::Table& t) {
    reference::bind(t, trajectory);
    t.add("publish_rate_hz", &publish_rate_hz, "preview publish rate", 1.0, 1000.0);
    t.add("start_mode", &start_mode,
          "odometry: the trajectory clock starts at the first odometry and ramps in from the vehicle's position; "
          "immediate: start now from start.p_m",
          {"odometry", "immediate"});
    t.add("start_delay_s", &start_delay_s, "hold the start point this long before the trajectory clock runs", 0.0, 60.0);
    t.add("frame_id", &frame_id, "header.frame_id of the published messages");
  }
};

void run(app::Context& ctx, Config config) {
  auto& p = ctx.participant();
  dds::Writer<trajectory_msgs::msg::MultiDOFJointTrajectory, trajectory_msgs::msg::MultiDOFJointTrajectoryPubSubType>
      ref_writer(p, ctx.topic("reference"), dds::Qos::state());
  dds::Writer<geometry_msgs::msg::PoseStamped, geometry_msgs::msg::PoseStampedPubSubType> setpoint_writer(
      p, ctx.topic("setpoint"), dds::Qos::state());
  std::mutex mutex;
  std::optional<Eigen::Vector3d> first_p_W;
  std::optional<double> first_yaw;
  auto odom_reader = std::make_unique<dds::Reader<nav_msgs::msg::Odometry, nav_msgs::msg::OdometryPubSubType>>(
      p, ctx.topic("odometry"), dds::Qos::state(), [&](const nav_msgs::msg::Odometry& m, const dds::SampleMeta&) {
        OdometrySample s;
        if (!convert::from_msg(m, s)) return;
        std::lock_guard<std::mutex> lock(mutex);
        if (!first_p_W) {
          first_p_W = s.p_W;
          first_yaw = euler_zyx_rad(s.q_W_B).z();
        }
      });
  auto& m_published = ctx.metrics().counter("edgefly_reference_published_total", "previews published");
  ctx.serve_http([] { return metrics::Health{}; });

  if (config.start_mode == "odometry") {
    ctx.log().info("waiting for {} to start the {} from the vehicle's position ...", ctx.topic("odometry"),
                   config.trajectory.type);
    while (!ctx.sleep_or_shutdown(std::chrono::milliseconds(10))) {
      std::lock_guard<std::mutex> lock(mutex);
      if (first_p_W) break;
    }
    if (ctx.shutdown_requested()) return;
    std::lock_guard<std::mutex> lock(mutex);
    config.trajectory.start.p_m = {first_p_W->x(), first_p_W->y(), first_p_W->z()};
    config.trajectory.start.yaw_rad = *first_yaw;
    // The start moved: the limits must hold for the ramp from here too.
    if (auto errors = reference::validate(config.trajectory); !errors.empty())
      throw params::ConfigError("start from odometry (" + std::to_string(first_p_W->x()) + ", " +
                                std::to_string(first_p_W->y()) + ", " + std::to_string(first_p_W->z()) +
                                "): " + params::join(errors));
  }
  odom_reader.reset();
  const Trajectory trajectory = Trajectory::from_params(config.trajectory);
  const TimeNs t0 = now_wall_ns() + s_to_ns(config.start_delay_s);
  const int count = preview_count(config.trajectory);
  ctx.log().info("{}: {:.1f} s (ramp-in {:.1f} s), preview {} samples every {} s, publishing at {} Hz", trajectory.type(),
                 trajectory.duration_s(), trajectory.ramp_duration_s(), count, config.trajectory.preview.dt_s,
                 config.publish_rate_hz);
  RateLoop loop(config.publish_rate_hz);
  ReferencePreview preview;
  preview.samples.reserve(static_cast<std::size_t>(count));
  trajectory_msgs::msg::MultiDOFJointTrajectory msg;
  geometry_msgs::msg::PoseStamped setpoint;
  const TimeNs dt_ns = s_to_ns(config.trajectory.preview.dt_s);
  while (!ctx.shutdown_requested()) {
    loop.wait();
    const TimeNs now = now_wall_ns();
    // Previews start on the trajectory's sample grid, at or just before now, so consecutive previews
    // agree sample for sample.
    const TimeNs since = std::max<TimeNs>(0, now - t0);
    const TimeNs stamp = t0 + (since / dt_ns) * dt_ns;
    fill_preview(trajectory, t0, stamp, config.trajectory.preview.dt_s, count, preview);
    convert::to_msg(preview, config.frame_id, msg);
    ref_writer.write(msg);
    convert::to_msg(preview.samples.front(), config.frame_id, setpoint);
    setpoint_writer.write(setpoint);
    m_published.inc();
  }
}

}  // namespace
}  // namespace edgefly::reference

int main(int argc, char** argv) {
  edgefly::reference::Config config;
  return edgefly::app::run(
      argc, argv,
      {"edgefly-reference-generator", "Publishes the reference trajectory (circle, helix, ...) as a preview",
       "reference_generator"},
      [&](edgefly::params::Table& t, CLI::App&) { config.bind(t); },
      [&](edgefly::app::Context& ctx) { edgefly::reference::run(ctx, config); });
}
