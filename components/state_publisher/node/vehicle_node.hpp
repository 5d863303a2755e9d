// The vehicle node: DDS I/O around the simulated multirotor (vehicle_core: the URDF-described
// vehicle, its onboard attitude controller and estimate noise). Runs in real time, paced on the
// monotonic clock; takes mav_msgs/RollPitchYawrateThrust and publishes nav_msgs/Odometry stamped with
// the robot clock (optionally the exact state beside it, for scoring only).
#pragma once

#include "edgefly/common/app.hpp"
#include "edgefly/state_publisher/vehicle_config.hpp"

#include <memory>
#include <string>

namespace edgefly::vehicle {

struct NodeConfig {
  VehicleConfig vehicle;  // urdf, odometry_rate_hz, urdf.*, sim.* (shared with edgefly-fleet-sim)
  double max_catch_up_s = 1.0;
  std::string frame_id = "world";
  std::string ground_truth_topic;  // "" = none; else the exact state is published here too
  void bind(params::Table& t);
};

class VehicleNode {
 public:
  VehicleNode(app::Context& ctx, const NodeConfig& config);
  ~VehicleNode();
  VehicleNode(const VehicleNode&) = delete;
  VehicleNode& operator=(const VehicleNode&) = delete;

  /// One odometry period: simulates the real time passed since the last tick (in steps of the
  /// period, at most max_catch_up_s after a stall) and publishes the odometry.
  void tick();
  /// tick() at odometry_rate_hz until shutdown, then a one-line account.
  void run();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace edgefly::vehicle
