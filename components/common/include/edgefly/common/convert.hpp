// Conversions between the IDL messages and edgefly's domain types (types.hpp), done once at the
// node boundary. Every from_msg checks finiteness; callers reject what fails.
#pragma once

#include "edgefly/common/types.hpp"

#include <builtin_interfaces/msg/Time.h>
#include <geometry_msgs/msg/PoseStamped.h>
#include <mav_msgs/msg/RollPitchYawrateThrust.h>
#include <nav_msgs/msg/Odometry.h>
#include <trajectory_msgs/msg/MultiDOFJointTrajectory.h>

#include <string>

namespace edgefly::convert {

builtin_interfaces::msg::Time to_msg_time(TimeNs t_ns);
TimeNs from_msg_time(const builtin_interfaces::msg::Time& t);

void to_msg(const OdometrySample& in, const std::string& frame_id, const std::string& child_frame_id,
            nav_msgs::msg::Odometry& out);
/// False if any field is non-finite or the quaternion is not unit length (within 1e-3).
bool from_msg(const nav_msgs::msg::Odometry& in, OdometrySample& out);

void to_msg(const AttitudeThrustCommand& in, mav_msgs::msg::RollPitchYawrateThrust& out);
bool from_msg(const mav_msgs::msg::RollPitchYawrateThrust& in, AttitudeThrustCommand& out);

/// Reference preview <-> MultiDOFJointTrajectory: header.stamp = absolute time of points[0]
/// (= time_from_start 0); points evenly spaced by preview.dt_s.
void to_msg(const ReferencePreview& in, const std::string& frame_id, trajectory_msgs::msg::MultiDOFJointTrajectory& out);
/// False if non-finite, empty, or points not evenly spaced (1 us tolerance).
bool from_msg(const trajectory_msgs::msg::MultiDOFJointTrajectory& in, ReferencePreview& out);

void to_msg(const ReferenceSample& in, const std::string& frame_id, geometry_msgs::msg::PoseStamped& out);

}  // namespace edgefly::convert
