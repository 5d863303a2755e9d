// The DDS reader and writer of each loop message: every IDL type paired with its generated
// PubSubType once, here, so the executables name what they read and write (dds::OdometryReader)
// instead of repeating the template pair.
#pragma once

#include "edgefly/common/dds.hpp"

#include <edgefly/msg/LoopTimingPubSubTypes.h>
#include <edgefly/msg/MpcCommandPubSubTypes.h>
#include <edgefly/msg/MpcDiagnosticsPubSubTypes.h>
#include <edgefly/msg/RelayStatusPubSubTypes.h>
#include <geometry_msgs/msg/PoseStampedPubSubTypes.h>
#include <mav_msgs/msg/RollPitchYawrateThrustPubSubTypes.h>
#include <nav_msgs/msg/OdometryPubSubTypes.h>
#include <trajectory_msgs/msg/MultiDOFJointTrajectoryPubSubTypes.h>

namespace edgefly::dds {

using OdometryReader = Reader<nav_msgs::msg::Odometry, nav_msgs::msg::OdometryPubSubType>;
using OdometryWriter = Writer<nav_msgs::msg::Odometry, nav_msgs::msg::OdometryPubSubType>;
using ReferenceReader =
    Reader<trajectory_msgs::msg::MultiDOFJointTrajectory, trajectory_msgs::msg::MultiDOFJointTrajectoryPubSubType>;
using ReferenceWriter =
    Writer<trajectory_msgs::msg::MultiDOFJointTrajectory, trajectory_msgs::msg::MultiDOFJointTrajectoryPubSubType>;
using SetpointWriter = Writer<geometry_msgs::msg::PoseStamped, geometry_msgs::msg::PoseStampedPubSubType>;
using AttitudeReader = Reader<mav_msgs::msg::RollPitchYawrateThrust, mav_msgs::msg::RollPitchYawrateThrustPubSubType>;
using AttitudeWriter = Writer<mav_msgs::msg::RollPitchYawrateThrust, mav_msgs::msg::RollPitchYawrateThrustPubSubType>;
using MpcCommandReader = Reader<edgefly::msg::MpcCommand, edgefly::msg::MpcCommandPubSubType>;
using MpcCommandWriter = Writer<edgefly::msg::MpcCommand, edgefly::msg::MpcCommandPubSubType>;
using MpcDiagnosticsWriter = Writer<edgefly::msg::MpcDiagnostics, edgefly::msg::MpcDiagnosticsPubSubType>;
using LoopTimingReader = Reader<edgefly::msg::LoopTiming, edgefly::msg::LoopTimingPubSubType>;
using LoopTimingWriter = Writer<edgefly::msg::LoopTiming, edgefly::msg::LoopTimingPubSubType>;
using RelayStatusReader = Reader<edgefly::msg::RelayStatus, edgefly::msg::RelayStatusPubSubType>;
using RelayStatusWriter = Writer<edgefly::msg::RelayStatus, edgefly::msg::RelayStatusPubSubType>;

}  // namespace edgefly::dds
