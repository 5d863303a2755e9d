// The relay's onboard controller for FALLBACK (position hold) and LAND (descent): a PD on position
// and velocity with gravity compensation, mapped to mass-normalised thrust and roll/pitch in the yaw
// frame (the inputs of the paper's model, Eq. 1).
#pragma once

#include "edgefly/command_relay/input_limiter.hpp"
#include "edgefly/common/types.hpp"

namespace edgefly::relay {

struct FallbackGains {
  double kp_xy = 2.0, kd_xy = 2.8;
  double kp_z = 4.0, kd_z = 4.0;
  double kp_yaw = 1.0;
  double max_accel_xy_mps2 = 3.0;
};

/// a = Kp (p_ref - p) + Kd (v_ref - v) + g z; tilt limited so |a_xy| <= a_z tan(max_tilt);
/// thrust = |a|, pitch = atan2(a_x', a_z), roll = atan2(-a_y', sqrt(a_x'^2 + a_z^2)) with ' the yaw frame.
PlanStep position_hold(const FallbackGains& gains, const InputLimits& limits, const Eigen::Vector3d& p_ref_W,
                       const Eigen::Vector3d& v_ref_W, double yaw_ref_rad, const OdometrySample& odom);

}  // namespace edgefly::relay
