// PD position hold with gravity compensation (mav_control_rw's failsafe idea, without ROS).
#include "edgefly/command_relay/fallback_controller.hpp"

#include <algorithm>
#include <cmath>

namespace edgefly::relay {

PlanStep position_hold(const FallbackGains& k, const InputLimits& limits, const Eigen::Vector3d& p_ref_W,
                       const Eigen::Vector3d& v_ref_W, double yaw_ref_rad, const OdometrySample& odom) {
  const Eigen::Vector3d e_p = p_ref_W - odom.p_W;
  const Eigen::Vector3d e_v = v_ref_W - odom.v_W;
  Eigen::Vector2d a_xy(k.kp_xy * e_p.x() + k.kd_xy * e_v.x(), k.kp_xy * e_p.y() + k.kd_xy * e_v.y());
  double a_z = std::clamp(k.kp_z * e_p.z() + k.kd_z * e_v.z() + kGravity_mps2, limits.thrust_min_mps2, limits.thrust_max_mps2);
  // Horizontal demand limited by the hold's own bound and by the tilt the vehicle may take.
  const double a_xy_max = std::min(k.max_accel_xy_mps2, a_z * std::tan(limits.max_tilt_rad));
  if (a_xy.norm() > a_xy_max) a_xy *= a_xy_max / a_xy.norm();
  const double yaw = euler_zyx_rad(odom.q_W_B).z();
  const double c = std::cos(yaw), s = std::sin(yaw);
  const double ax = c * a_xy.x() + s * a_xy.y();   // yaw frame
  const double ay = -s * a_xy.x() + c * a_xy.y();
  PlanStep u;
  u.thrust_mps2 = std::sqrt(ax * ax + ay * ay + a_z * a_z);
  u.pitch_rad = std::atan2(ax, a_z);
  u.roll_rad = std::atan2(-ay, std::sqrt(ax * ax + a_z * a_z));
  u.yaw_rate_rad_s = k.kp_yaw * wrap_pi(yaw_ref_rad - yaw);
  return u;
}

}  // namespace edgefly::relay
