// Every message type edgefly defines, with a filler that sets each field to a distinct value, for
// the two-process round-trip test. X(Msg, PubSubType, expected registered type name)
#pragma once

#include <builtin_interfaces/msg/DurationPubSubTypes.h>
#include <builtin_interfaces/msg/TimePubSubTypes.h>
#include <std_msgs/msg/HeaderPubSubTypes.h>
#include <edgefly/msg/LoopTimingPubSubTypes.h>
#include <edgefly/msg/MpcCommandPubSubTypes.h>
#include <edgefly/msg/MpcDiagnosticsPubSubTypes.h>
#include <edgefly/msg/PlanInputPubSubTypes.h>
#include <edgefly/msg/RelayStatusPubSubTypes.h>
#include <geometry_msgs/msg/PointPubSubTypes.h>
#include <geometry_msgs/msg/PosePubSubTypes.h>
#include <geometry_msgs/msg/PoseStampedPubSubTypes.h>
#include <geometry_msgs/msg/PoseWithCovariancePubSubTypes.h>
#include <geometry_msgs/msg/QuaternionPubSubTypes.h>
#include <geometry_msgs/msg/TransformPubSubTypes.h>
#include <geometry_msgs/msg/TwistPubSubTypes.h>
#include <geometry_msgs/msg/TwistWithCovariancePubSubTypes.h>
#include <geometry_msgs/msg/Vector3PubSubTypes.h>
#include <mav_msgs/msg/RollPitchYawrateThrustPubSubTypes.h>
#include <nav_msgs/msg/OdometryPubSubTypes.h>
#include <trajectory_msgs/msg/MultiDOFJointTrajectoryPointPubSubTypes.h>
#include <trajectory_msgs/msg/MultiDOFJointTrajectoryPubSubTypes.h>

#define EDGEFLY_MESSAGE_TYPES(X)                                                                           \
  X(builtin_interfaces::msg::Time, builtin_interfaces::msg::TimePubSubType, "builtin_interfaces::msg::dds_::Time_") \
  X(builtin_interfaces::msg::Duration, builtin_interfaces::msg::DurationPubSubType,                          \
    "builtin_interfaces::msg::dds_::Duration_")                                                              \
  X(std_msgs::msg::Header, std_msgs::msg::HeaderPubSubType, "std_msgs::msg::dds_::Header_")                  \
  X(geometry_msgs::msg::Vector3, geometry_msgs::msg::Vector3PubSubType, "geometry_msgs::msg::dds_::Vector3_") \
  X(geometry_msgs::msg::Point, geometry_msgs::msg::PointPubSubType, "geometry_msgs::msg::dds_::Point_")      \
  X(geometry_msgs::msg::Quaternion, geometry_msgs::msg::QuaternionPubSubType,                                \
    "geometry_msgs::msg::dds_::Quaternion_")                                                                 \
  X(geometry_msgs::msg::Pose, geometry_msgs::msg::PosePubSubType, "geometry_msgs::msg::dds_::Pose_")         \
  X(geometry_msgs::msg::PoseStamped, geometry_msgs::msg::PoseStampedPubSubType,                              \
    "geometry_msgs::msg::dds_::PoseStamped_")                                                                \
  X(geometry_msgs::msg::PoseWithCovariance, geometry_msgs::msg::PoseWithCovariancePubSubType,                \
    "geometry_msgs::msg::dds_::PoseWithCovariance_")                                                         \
  X(geometry_msgs::msg::Twist, geometry_msgs::msg::TwistPubSubType, "geometry_msgs::msg::dds_::Twist_")      \
  X(geometry_msgs::msg::TwistWithCovariance, geometry_msgs::msg::TwistWithCovariancePubSubType,              \
    "geometry_msgs::msg::dds_::TwistWithCovariance_")                                                        \
  X(geometry_msgs::msg::Transform, geometry_msgs::msg::TransformPubSubType,                                  \
    "geometry_msgs::msg::dds_::Transform_")                                                                  \
  X(nav_msgs::msg::Odometry, nav_msgs::msg::OdometryPubSubType, "nav_msgs::msg::dds_::Odometry_")            \
  X(trajectory_msgs::msg::MultiDOFJointTrajectoryPoint, trajectory_msgs::msg::MultiDOFJointTrajectoryPointPubSubType, \
    "trajectory_msgs::msg::dds_::MultiDOFJointTrajectoryPoint_")                                             \
  X(trajectory_msgs::msg::MultiDOFJointTrajectory, trajectory_msgs::msg::MultiDOFJointTrajectoryPubSubType,  \
    "trajectory_msgs::msg::dds_::MultiDOFJointTrajectory_")                                                  \
  X(mav_msgs::msg::RollPitchYawrateThrust, mav_msgs::msg::RollPitchYawrateThrustPubSubType,                  \
    "mav_msgs::msg::dds_::RollPitchYawrateThrust_")                                                          \
  X(edgefly::msg::PlanInput, edgefly::msg::PlanInputPubSubType, "edgefly::msg::PlanInput")                   \
  X(edgefly::msg::MpcCommand, edgefly::msg::MpcCommandPubSubType, "edgefly::msg::MpcCommand")                \
  X(edgefly::msg::MpcDiagnostics, edgefly::msg::MpcDiagnosticsPubSubType, "edgefly::msg::MpcDiagnostics")    \
  X(edgefly::msg::RelayStatus, edgefly::msg::RelayStatusPubSubType, "edgefly::msg::RelayStatus")             \
  X(edgefly::msg::LoopTiming, edgefly::msg::LoopTimingPubSubType, "edgefly::msg::LoopTiming")

namespace edgefly::test {

/// Distinct values from a running counter, so a swapped or dropped field shows up.
struct Filler {
  double next = 1.25;
  double d() { return next += 1.5; }
  std::int32_t i() { return static_cast<std::int32_t>(d()); }
  std::uint32_t u() { return static_cast<std::uint32_t>(d()); }

  void fill(builtin_interfaces::msg::Time& m) { m.sec(i()); m.nanosec(u()); }
  void fill(builtin_interfaces::msg::Duration& m) { m.sec(i()); m.nanosec(u()); }
  void fill(std_msgs::msg::Header& m) { fill(m.stamp()); m.frame_id("world_" + std::to_string(u())); }
  void fill(geometry_msgs::msg::Vector3& m) { m.x(d()); m.y(d()); m.z(d()); }
  void fill(geometry_msgs::msg::Point& m) { m.x(d()); m.y(d()); m.z(d()); }
  void fill(geometry_msgs::msg::Quaternion& m) { m.x(d()); m.y(d()); m.z(d()); m.w(d()); }
  void fill(geometry_msgs::msg::Pose& m) { fill(m.position()); fill(m.orientation()); }
  void fill(geometry_msgs::msg::PoseStamped& m) { fill(m.header()); fill(m.pose()); }
  void fill(geometry_msgs::msg::PoseWithCovariance& m) { fill(m.pose()); for (auto& c : m.covariance()) c = d(); }
  void fill(geometry_msgs::msg::Twist& m) { fill(m.linear()); fill(m.angular()); }
  void fill(geometry_msgs::msg::TwistWithCovariance& m) { fill(m.twist()); for (auto& c : m.covariance()) c = d(); }
  void fill(geometry_msgs::msg::Transform& m) { fill(m.translation()); fill(m.rotation()); }
  void fill(nav_msgs::msg::Odometry& m) { fill(m.header()); m.child_frame_id("uav1/base_link"); fill(m.pose()); fill(m.twist()); }
  void fill(trajectory_msgs::msg::MultiDOFJointTrajectoryPoint& m) {
    m.transforms().resize(2); m.velocities().resize(2); m.accelerations().resize(2);
    for (auto& t : m.transforms()) fill(t);
    for (auto& t : m.velocities()) fill(t);
    for (auto& t : m.accelerations()) fill(t);
    fill(m.time_from_start());
  }
  void fill(trajectory_msgs::msg::MultiDOFJointTrajectory& m) {
    fill(m.header()); m.joint_names({"base_link", "other"}); m.points().resize(3);
    for (auto& p : m.points()) fill(p);
  }
  void fill(mav_msgs::msg::RollPitchYawrateThrust& m) { fill(m.header()); m.roll(d()); m.pitch(d()); m.yaw_rate(d()); fill(m.thrust()); }
  void fill(edgefly::msg::PlanInput& m) { m.thrust_mps2(d()); m.roll_rad(d()); m.pitch_rad(d()); m.yaw_rate_rad_s(d()); }
  void fill(edgefly::msg::MpcCommand& m) {
    fill(m.header()); m.seq(u()); m.controller_id("mpc-a"); m.edge_host_id(0xfeedbeefcafe1234ULL);
    fill(m.odom_stamp()); fill(m.odom_receive_stamp()); fill(m.solve_start_stamp()); fill(m.solve_end_stamp());
    fill(m.send_stamp()); fill(m.plan_start_stamp()); m.dt_s(d()); m.delay_compensation_s(d());
    m.plan().resize(100);
    for (auto& p : m.plan()) fill(p);
    m.status(2); m.iterations(7); m.cost(d());
  }
  void fill(edgefly::msg::MpcDiagnostics& m) {
    fill(m.header()); m.controller_id("mpc-b"); m.backend("riccati"); m.seq(u()); m.status(1); m.iterations(3);
    m.cost(d()); m.solve_time_us(d()); m.max_defect(d()); m.delay_compensation_s(d()); m.horizon_steps(100);
    m.solves(u()); m.odom_rejected_nonfinite(u()); m.odom_rejected_stale(u()); m.odom_rejected_order(u());
    m.odom_rejected_range(u()); m.odom_rejected_future(u());
    m.ref_rejected(u()); m.solver_failures(u());
  }
  void fill(edgefly::msg::RelayStatus& m) {
    fill(m.header()); m.state(3); m.active_controller("mpc-a"); m.state_changes(u()); m.controller_switches(u());
    m.accepted(u()); m.rejected_stale(u()); m.rejected_order(u()); m.rejected_nonfinite(u()); m.rejected_range(u());
    m.rejected_coverage(u()); m.odom_rejected(u()); m.last_command_rtt_ms(d());
  }
  void fill(edgefly::msg::LoopTiming& m) {
    fill(m.header()); m.controller_id("mpc-a"); m.seq(u()); m.t_ttre_ms(d()); m.t_exec_ms(d()); m.t_tter_ms(d());
    m.rtt_ms(d()); m.solve_ms(d()); m.clock_offset_ms(d()); m.offset_exact(true);
  }
};

/// "builtin_interfaces::msg::Time" -> "builtin_interfaces_msg_Time" (for topic names).
inline std::string type_slug(std::string s) {
  std::string out;
  for (char c : s) out += (c == ':') ? '_' : c;
  std::string dedup;
  for (char c : out) if (!(c == '_' && !dedup.empty() && dedup.back() == '_')) dedup += c;
  return dedup;
}

}  // namespace edgefly::test
