// The wire contract: every IDL message's conversion to and from its domain type (types.hpp,
// loop_types.hpp), both directions side by side, done once at the node boundary. Each from_msg
// checks what the domain type promises (finite, unit quaternion, evenly spaced, known enum value)
// and returns false otherwise; callers reject what fails. Every function fills a caller-owned
// object whose storage is reused: none allocates once the strings and sequences have reached their
// size (test/unit/common/test_convert.cpp round-trips every message; the per-cycle allocation tests
// run these conversions). library edgefly::convert: generated message types, no DDS entities.
#pragma once

#include "edgefly/common/loop_types.hpp"
#include "edgefly/common/types.hpp"

#include <builtin_interfaces/msg/Time.h>
#include <edgefly/msg/LoopTiming.h>
#include <edgefly/msg/MpcCommand.h>
#include <edgefly/msg/MpcDiagnostics.h>
#include <edgefly/msg/PlanInput.h>
#include <edgefly/msg/RelayStatus.h>
#include <geometry_msgs/msg/PoseStamped.h>
#include <mav_msgs/msg/RollPitchYawrateThrust.h>
#include <nav_msgs/msg/Odometry.h>
#include <trajectory_msgs/msg/MultiDOFJointTrajectory.h>

#include <string>

namespace edgefly::convert {

// ---- builtin_interfaces/Time ------------------------------------------------------------------
builtin_interfaces::msg::Time to_msg_time(TimeNs t_ns);
TimeNs from_msg_time(const builtin_interfaces::msg::Time& t);

// ---- nav_msgs/Odometry <-> OdometrySample -----------------------------------------------------
void to_msg(const OdometrySample& in, const std::string& frame_id, const std::string& child_frame_id,
            nav_msgs::msg::Odometry& out);
/// False if any field is non-finite, the quaternion is not unit length (within 1e-3) or the stamp's
/// nanosec is out of range.
bool from_msg(const nav_msgs::msg::Odometry& in, OdometrySample& out);

// ---- mav_msgs/RollPitchYawrateThrust <-> AttitudeThrustCommand -------------------------------
void to_msg(const AttitudeThrustCommand& in, mav_msgs::msg::RollPitchYawrateThrust& out);
/// False if any field is non-finite.
bool from_msg(const mav_msgs::msg::RollPitchYawrateThrust& in, AttitudeThrustCommand& out);

// ---- trajectory_msgs/MultiDOFJointTrajectory <-> ReferencePreview ---------------------------
/// header.stamp = absolute time of points[0] (= time_from_start 0); points evenly spaced by dt_s.
void to_msg(const ReferencePreview& in, const std::string& frame_id, trajectory_msgs::msg::MultiDOFJointTrajectory& out);
/// False if non-finite, empty, or points not evenly spaced (1 us tolerance).
bool from_msg(const trajectory_msgs::msg::MultiDOFJointTrajectory& in, ReferencePreview& out);

// ---- geometry_msgs/PoseStamped <-> ReferenceSample (the setpoint: position and heading) ------
void to_msg(const ReferenceSample& in, const std::string& frame_id, geometry_msgs::msg::PoseStamped& out);
/// Position, yaw (from the quaternion) and stamp; velocity, acceleration and yaw rate are zeroed.
/// False if non-finite or the quaternion is not unit length (within 1e-3).
bool from_msg(const geometry_msgs::msg::PoseStamped& in, ReferenceSample& out);

// ---- edgefly/PlanInput <-> PlanStep ----------------------------------------------------------
void to_msg(const PlanStep& in, edgefly::msg::PlanInput& out);
void from_msg(const edgefly::msg::PlanInput& in, PlanStep& out);

// ---- edgefly/MpcCommand <-> MpcCommand -------------------------------------------------------
/// Everything, the send stamp included (header.stamp = send_stamp, frame "world"). An MPC that
/// takes the send stamp at the last moment calls set_send_stamp() after this.
void to_msg(const MpcCommand& in, edgefly::msg::MpcCommand& out);
/// The send stamp and header stamp, just before the write.
void set_send_stamp(TimeNs send_ns, edgefly::msg::MpcCommand& out);
/// Field by field, as received: judging it (finite, in range, fresh) is the relay's validator's job.
/// The plan is resized in place (no allocation once its capacity is reached).
void from_msg(const edgefly::msg::MpcCommand& in, MpcCommand& out);

// ---- edgefly/MpcDiagnostics <-> MpcDiagnosticsSample -----------------------------------------
void to_msg(const MpcDiagnosticsSample& in, edgefly::msg::MpcDiagnostics& out);
void from_msg(const edgefly::msg::MpcDiagnostics& in, MpcDiagnosticsSample& out);

// ---- edgefly/LoopTiming <-> LoopTimingSample -------------------------------------------------
void to_msg(const LoopTimingSample& in, edgefly::msg::LoopTiming& out);
void from_msg(const edgefly::msg::LoopTiming& in, LoopTimingSample& out);

// ---- edgefly/RelayStatus <-> RelayStatusSample -----------------------------------------------
void to_msg(const RelayStatusSample& in, edgefly::msg::RelayStatus& out);
/// False if state is not one of RelayStatus_Constants::STATE_* (the other fields are still copied).
bool from_msg(const edgefly::msg::RelayStatus& in, RelayStatusSample& out);

}  // namespace edgefly::convert
