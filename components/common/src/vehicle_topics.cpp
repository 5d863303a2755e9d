// The vehicle topic table (see vehicle_topics.hpp).
#include "edgefly/common/vehicle_topics.hpp"

#include <edgefly/msg/LoopTimingPubSubTypes.h>
#include <edgefly/msg/MpcCommandPubSubTypes.h>
#include <edgefly/msg/MpcDiagnosticsPubSubTypes.h>
#include <edgefly/msg/RelayStatusPubSubTypes.h>
#include <geometry_msgs/msg/PoseStampedPubSubTypes.h>
#include <mav_msgs/msg/RollPitchYawrateThrustPubSubTypes.h>
#include <nav_msgs/msg/OdometryPubSubTypes.h>
#include <trajectory_msgs/msg/MultiDOFJointTrajectoryPubSubTypes.h>

#include <stdexcept>

namespace edgefly::topics {
namespace {

template <class PubSubType>
VehicleTopic entry(const std::string& name, const dds::Qos& offered) {
  VehicleTopic t{name, dds::RawTypeInfo::of<PubSubType>(), "", nullptr, offered};
  t.ros_type = ros2::ros_type_name(t.type.name);
  t.schema = ros2::find_schema(t.ros_type);
  if (t.schema == nullptr)
    throw std::logic_error("topic " + name + ": no ros2msg schema was generated for " + t.ros_type +
                           " (is its IDL file under idl/?)");
  return t;
}

}  // namespace

const std::vector<VehicleTopic>& vehicle_topics() {
  // The components that publish them, and the QoS their writers use: state publisher (odometry),
  // reference generator (reference, setpoint), MPC (mpc/*; the command as without hot standby),
  // relay (relay/*, command/*).
  static const std::vector<VehicleTopic> all = {
      entry<nav_msgs::msg::OdometryPubSubType>("odometry", dds::Qos::state()),
      // The simulator's exact state beside a noisy estimate (state publisher ground_truth_topic).
      entry<nav_msgs::msg::OdometryPubSubType>("ground_truth/odometry", dds::Qos::state()),
      entry<trajectory_msgs::msg::MultiDOFJointTrajectoryPubSubType>("reference", dds::Qos::state()),
      entry<geometry_msgs::msg::PoseStampedPubSubType>("setpoint", dds::Qos::state()),
      entry<edgefly::msg::MpcCommandPubSubType>("mpc/command", dds::Qos::command()),
      entry<edgefly::msg::MpcDiagnosticsPubSubType>("mpc/diagnostics", dds::Qos::stream(10)),
      entry<edgefly::msg::LoopTimingPubSubType>("relay/loop_timing", dds::Qos::stream(50)),
      entry<edgefly::msg::RelayStatusPubSubType>("relay/status", dds::Qos::status()),
      entry<mav_msgs::msg::RollPitchYawrateThrustPubSubType>("command/roll_pitch_yawrate_thrust", dds::Qos::state()),
  };
  return all;
}

const VehicleTopic& vehicle_topic(const std::string& name) {
  std::string known;
  for (const auto& t : vehicle_topics()) {
    if (t.name == name) return t;
    known += (known.empty() ? "" : ", ") + t.name;
  }
  throw std::out_of_range("no vehicle topic '" + name + "' (known: " + known + ")");
}

}  // namespace edgefly::topics
