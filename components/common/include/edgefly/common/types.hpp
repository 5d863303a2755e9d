// Domain types shared by the cores of every component: SI units, Eigen, no DDS.
// IDL messages are converted to and from these once, at the node boundary (convert.hpp).
#pragma once

#include "edgefly/wire_names.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace edgefly {

constexpr double kGravity_mps2 = 9.80665;

/// Nanoseconds on some clock (see clock.hpp); int64 covers ±292 years.
using TimeNs = std::int64_t;

constexpr double ns_to_s(TimeNs t_ns) { return static_cast<double>(t_ns) * 1e-9; }
/// Rounds to the nearest nanosecond: truncation turned 0.29 s into 289999999 ns, so a step of a
/// whole number of periods fell one nanosecond short of the period boundary it was computed for.
constexpr TimeNs s_to_ns(double t_s) {
  return static_cast<TimeNs>(t_s * 1e9 + (t_s < 0.0 ? -0.5 : 0.5));
}

/// MpcCommand.status: set by the MPC, read by the relay (a safe plan is not fresh) and the recorder.
/// The values are idl/edgefly/msg/MpcCommand.idl's MpcCommand_Constants (checked in convert.cpp).
enum class CommandStatus : std::uint8_t {
  kOk = 0,             // solver converged within tolerance
  kMaxIterations = 1,  // iteration cap hit; the plan is usable (finite, within bounds)
  kSafePlan = 2,       // invalid input or solver failure: a hover plan, not a fresh command
};

/// The name on the wire ("OK", "MAX_ITERATIONS", "SAFE_PLAN"), from the IDL constants.
constexpr const char* to_string(CommandStatus status) { return wire::command_status_name(static_cast<std::uint8_t>(status)); }

/// The name of an MpcCommand.status octet as it comes off the wire: any value, "UNKNOWN" past 2.
constexpr const char* command_status_name(std::uint8_t status) { return wire::command_status_name(status); }

/// RelayStatus.state: the relay's failsafe state (docs/relay.md). The values are
/// idl/edgefly/msg/RelayStatus.idl's RelayStatus_Constants (checked in convert.cpp).
enum class RelayState : std::uint8_t { kWait = 0, kNominal = 1, kCoast = 2, kFallback = 3, kLand = 4, kDisarmed = 5 };

/// The name on the wire ("WAIT", "NOMINAL", ...), from the IDL constants.
constexpr const char* to_string(RelayState state) { return wire::relay_state_name(static_cast<std::uint8_t>(state)); }

/// One odometry sample of the vehicle, as nav_msgs/Odometry carries it in edgefly.
struct OdometrySample {
  TimeNs stamp_ns = 0;                                   // robot clock, when the state was sampled
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();         // [m] position, world (ENU, z up)
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();         // [m/s] velocity, world
  Eigen::Quaterniond q_W_B = Eigen::Quaterniond::Identity();  // body -> world
  Eigen::Vector3d w_B = Eigen::Vector3d::Zero();         // [rad/s] body rates, body frame
};

/// Whether a finite odometry sample is physically plausible: |x|, |y|, |z| <= max_position_m and
/// |v_W| <= max_speed_mps. The one range check of odometry, for the MPC's input gate and the relay's
/// fallback input alike (a rogue or broken publisher's finite garbage).
inline bool odometry_plausible(const OdometrySample& s, double max_position_m, double max_speed_mps) {
  return !(s.p_W.array().abs() > max_position_m).any() && !(s.v_W.norm() > max_speed_mps);
}

/// One sample of the reference trajectory.
struct ReferenceSample {
  TimeNs t_ns = 0;                                       // absolute robot time of this sample
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();         // [m]
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();         // [m/s]
  Eigen::Vector3d a_W = Eigen::Vector3d::Zero();         // [m/s^2]
  double yaw_rad = 0.0;                                  // [rad] heading about world z
  double yaw_rate_rad_s = 0.0;                           // [rad/s]
};

/// A reference preview: evenly spaced samples starting at samples.front().t_ns.
struct ReferencePreview {
  TimeNs stamp_ns = 0;                                   // robot time of samples[0]
  double dt_s = 0.01;                                    // [s] spacing
  std::vector<ReferenceSample> samples;
};

/// One step of a planned input sequence (mirrors edgefly::msg::PlanInput).
struct PlanStep {
  double thrust_mps2 = kGravity_mps2;                    // [m/s^2] mass-normalised thrust
  double roll_rad = 0.0;                                 // [rad] roll reference, yaw frame
  double pitch_rad = 0.0;                                // [rad] pitch reference, yaw frame
  double yaw_rate_rad_s = 0.0;                           // [rad/s]
};

/// A command that the vehicle's flight controller takes (mirrors mav_msgs/RollPitchYawrateThrust).
struct AttitudeThrustCommand {
  TimeNs stamp_ns = 0;                                   // robot time the command is for
  double roll_rad = 0.0;
  double pitch_rad = 0.0;
  double yaw_rate_rad_s = 0.0;
  double thrust_n = 0.0;                                 // [N] collective thrust along body z
};

/// Roll / pitch / yaw (ZYX Euler) of a body->world quaternion.
inline Eigen::Vector3d euler_zyx_rad(const Eigen::Quaterniond& q_W_B) {
  const Eigen::Matrix3d R = q_W_B.normalized().toRotationMatrix();
  const double roll = std::atan2(R(2, 1), R(2, 2));
  const double pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  const double yaw = std::atan2(R(1, 0), R(0, 0));
  return {roll, pitch, yaw};
}

/// Wraps an angle to (-pi, pi].
inline double wrap_pi(double a_rad) {
  constexpr double kPi = 3.14159265358979323846;
  a_rad = std::fmod(a_rad + kPi, 2.0 * kPi);
  if (a_rad <= 0.0) a_rad += 2.0 * kPi;
  return a_rad - kPi;
}

}  // namespace edgefly
