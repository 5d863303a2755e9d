// The reference node (see reference_node.hpp).
#include "reference_node.hpp"

#include "edgefly/common/clock.hpp"
#include "edgefly/common/convert.hpp"

#include <geometry_msgs/msg/PoseStampedPubSubTypes.h>
#include <nav_msgs/msg/OdometryPubSubTypes.h>
#include <trajectory_msgs/msg/MultiDOFJointTrajectoryPubSubTypes.h>

#include <algorithm>
#include <mutex>
#include <optional>

namespace edgefly::reference {

void NodeConfig::bind(params::Table& t) {
  reference::bind(t, trajectory);
  t.add("publish_rate_hz", &publish_rate_hz, "preview publish rate", 1.0, 1000.0);
  t.add("start_mode", &start_mode,
        "odometry: the trajectory clock starts at the first odometry and ramps in from the vehicle's position; "
        "immediate: start now from start.p_m",
        {"odometry", "immediate"});
  t.add("start_delay_s", &start_delay_s, "hold the start point this long before the trajectory clock runs", 0.0, 60.0);
  t.add("frame_id", &frame_id, "header.frame_id of the published messages");
}

using ReferenceWriter =
    dds::Writer<trajectory_msgs::msg::MultiDOFJointTrajectory, trajectory_msgs::msg::MultiDOFJointTrajectoryPubSubType>;
using SetpointWriter = dds::Writer<geometry_msgs::msg::PoseStamped, geometry_msgs::msg::PoseStampedPubSubType>;
using OdomReader = dds::Reader<nav_msgs::msg::Odometry, nav_msgs::msg::OdometryPubSubType>;

struct ReferenceNode::Impl {
  Impl(app::Context& c, const NodeConfig& cfg)
      : ctx(c),
        config(cfg),
        m_published(c.metrics().counter("edgefly_reference_published_total", "previews published")),
        ref_writer(c.participant(), c.topic("reference"), dds::Qos::state()),
        setpoint_writer(c.participant(), c.topic("setpoint"), dds::Qos::state()) {
    odom_reader = std::make_unique<OdomReader>(
        ctx.participant(), ctx.topic("odometry"), dds::Qos::state(),
        [this](const nav_msgs::msg::Odometry& m, const dds::SampleMeta&) {
          OdometrySample s;
          if (!convert::from_msg(m, s)) return;
          std::lock_guard<std::mutex> lock(mutex);
          if (!first_p_W) {
            first_p_W = s.p_W;
            first_yaw = euler_zyx_rad(s.q_W_B).z();
          }
        });
    ctx.serve_http([] { return metrics::Health{}; });
  }

  app::Context& ctx;
  NodeConfig config;  // start() moves trajectory.start to the vehicle
  metrics::Counter& m_published;
  std::mutex mutex;
  std::optional<Eigen::Vector3d> first_p_W;
  std::optional<double> first_yaw;
  std::optional<Trajectory> trajectory;
  TimeNs t0 = 0;
  TimeNs dt_ns = 0;
  int count = 0;
  ReferencePreview preview;
  trajectory_msgs::msg::MultiDOFJointTrajectory msg;
  geometry_msgs::msg::PoseStamped setpoint;
  ReferenceWriter ref_writer;
  SetpointWriter setpoint_writer;
  std::unique_ptr<OdomReader> odom_reader;  // until start(); last, so destroyed first
};

ReferenceNode::ReferenceNode(app::Context& ctx, const NodeConfig& config) : impl_(std::make_unique<Impl>(ctx, config)) {}

ReferenceNode::~ReferenceNode() = default;

bool ReferenceNode::start() {
  Impl& n = *impl_;
  auto& cfg = n.config;
  if (cfg.start_mode == "odometry") {
    n.ctx.log().info("waiting for {} to start the {} from the vehicle's position ...", n.ctx.topic("odometry"),
                     cfg.trajectory.type);
    while (!n.ctx.sleep_or_shutdown(std::chrono::milliseconds(10))) {
      std::lock_guard<std::mutex> lock(n.mutex);
      if (n.first_p_W) break;
    }
    if (n.ctx.shutdown_requested()) return false;
    std::lock_guard<std::mutex> lock(n.mutex);
    cfg.trajectory.start.p_m = {n.first_p_W->x(), n.first_p_W->y(), n.first_p_W->z()};
    cfg.trajectory.start.yaw_rad = *n.first_yaw;
    // The start moved: the limits must hold for the ramp from here too.
    if (auto errors = reference::validate(cfg.trajectory); !errors.empty())
      throw params::ConfigError("start from odometry (" + std::to_string(n.first_p_W->x()) + ", " +
                                std::to_string(n.first_p_W->y()) + ", " + std::to_string(n.first_p_W->z()) +
                                "): " + params::join(errors));
  }
  n.odom_reader.reset();
  n.trajectory = Trajectory::from_params(cfg.trajectory);
  n.t0 = now_wall_ns() + s_to_ns(cfg.start_delay_s);
  n.count = preview_count(cfg.trajectory);
  n.dt_ns = s_to_ns(cfg.trajectory.preview.dt_s);
  n.preview.samples.reserve(static_cast<std::size_t>(n.count));
  n.ctx.log().info("{}: {:.1f} s (ramp-in {:.1f} s), preview {} samples every {} s, publishing at {} Hz",
                   n.trajectory->type(), n.trajectory->duration_s(), n.trajectory->ramp_duration_s(), n.count,
                   cfg.trajectory.preview.dt_s, cfg.publish_rate_hz);
  return true;
}

void ReferenceNode::tick() {
  Impl& n = *impl_;
  const TimeNs now = now_wall_ns();
  // Previews start on the trajectory's sample grid, at or just before now, so consecutive previews
  // agree sample for sample.
  const TimeNs since = std::max<TimeNs>(0, now - n.t0);
  const TimeNs stamp = n.t0 + (since / n.dt_ns) * n.dt_ns;
  fill_preview(*n.trajectory, n.t0, stamp, n.config.trajectory.preview.dt_s, n.count, n.preview);
  convert::to_msg(n.preview, n.config.frame_id, n.msg);
  n.ref_writer.write(n.msg);
  convert::to_msg(n.preview.samples.front(), n.config.frame_id, n.setpoint);
  n.setpoint_writer.write(n.setpoint);
  n.m_published.inc();
}

void ReferenceNode::run() {
  if (!start()) return;
  RateLoop loop(impl_->config.publish_rate_hz);
  while (!impl_->ctx.shutdown_requested()) {
    loop.wait();
    tick();
  }
}

}  // namespace edgefly::reference
