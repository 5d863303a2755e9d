// The reference node: publishes the reference trajectory (reference_core) as a preview of
// absolute-time samples (trajectory_msgs/MultiDOFJointTrajectory) covering at least the MPC horizon,
// plus the current setpoint (geometry_msgs/PoseStamped) for viewers. By default the trajectory clock
// starts at the first odometry, ramping in from where the vehicle is.
#pragma once

#include "edgefly/common/app.hpp"
#include "edgefly/reference_generator/trajectory.hpp"

#include <memory>
#include <string>

namespace edgefly::reference {

struct NodeConfig {
  Params trajectory;
  double publish_rate_hz = 100.0;
  std::string start_mode = "odometry";  // odometry: start at the vehicle's first odometry; immediate
  double start_delay_s = 0.5;           // hold the start point this long before the ramp
  std::string frame_id = "world";
  void bind(params::Table& t);
};

class ReferenceNode {
 public:
  ReferenceNode(app::Context& ctx, const NodeConfig& config);
  ~ReferenceNode();
  ReferenceNode(const ReferenceNode&) = delete;
  ReferenceNode& operator=(const ReferenceNode&) = delete;

  /// start_mode odometry: waits for the first odometry and starts from the vehicle's position (the
  /// limits are checked again for the ramp from there; params::ConfigError if they fail). false when
  /// shut down while waiting. Builds the trajectory; its clock starts start_delay_s from now.
  bool start();
  /// Publishes one preview and setpoint at the current time (after start()).
  void tick();
  /// start(), then tick() at publish_rate_hz until shutdown.
  void run();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace edgefly::reference
