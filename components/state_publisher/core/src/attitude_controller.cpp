// Onboard attitude controller and mixer. Cascade: SO(3) attitude error -> body-rate command (P),
// rate error -> angular acceleration (P) -> torque (I * alpha + w x I w), then the allocation
// pseudo-inverse. With a fast inner loop the roll/pitch closed loop is close to first order with
// tau ~ 1/angle_gain; the motor lag and the finite inner gain add the rest (docs/vehicle.md).
#include "edgefly/state_publisher/attitude_controller.hpp"

#include <Eigen/LU>

#include <algorithm>
#include <cmath>

namespace edgefly::vehicle {

Mixer::Mixer(const VehicleParams& vehicle) {
  const int n = vehicle.rotor_count();
  A_.resize(4, n);
  const double k_f = vehicle.motor_constant_n_s2;
  for (int i = 0; i < n; ++i) {
    const RotorParams& r = vehicle.rotors[static_cast<std::size_t>(i)];
    // thrust, roll = y f, pitch = -x f, yaw = -spin k_m f (reaction moment), f = k_f u, u = w^2
    A_.col(i) << k_f, k_f * r.p_B.y(), -k_f * r.p_B.x(), -static_cast<double>(r.spin) * vehicle.moment_constant_m * k_f;
  }
  // Right pseudo-inverse A^T (A A^T)^-1: the least-squares split among redundant rotors (hexa).
  // The loader guarantees rank 4, so A A^T is invertible.
  const Eigen::Matrix4d AAt = A_ * A_.transpose();
  A_pinv_ = A_.transpose() * AAt.inverse();
  max_speed_sq_ = vehicle.max_rot_velocity_rad_s * vehicle.max_rot_velocity_rad_s;
}

RotorVector Mixer::rotor_speeds(double thrust_n, const Eigen::Vector3d& torque_B) const {
  // Squared speeds without yaw, plus the part the yaw torque adds; yaw is scaled down first when a
  // rotor would leave [0, max]: it is the weakest axis and the least needed to stay upright.
  const RotorVector u_base = A_pinv_ * Eigen::Vector4d(thrust_n, torque_B.x(), torque_B.y(), 0.0);
  const RotorVector u_yaw = A_pinv_.col(3) * torque_B.z();
  double scale = 1.0;
  for (int i = 0; i < u_base.size(); ++i) {
    if (u_base(i) < 0.0 || u_base(i) > max_speed_sq_) {
      scale = 0.0;  // roll/pitch/thrust alone already saturate: no room for yaw
      break;
    }
    const double u = u_base(i) + u_yaw(i);
    if (u < 0.0) scale = std::min(scale, u_base(i) / -u_yaw(i));
    if (u > max_speed_sq_) scale = std::min(scale, (max_speed_sq_ - u_base(i)) / u_yaw(i));
  }
  const RotorVector u = (u_base + scale * u_yaw).cwiseMax(0.0).cwiseMin(max_speed_sq_);
  return u.cwiseSqrt();
}

AttitudeController::AttitudeController(const VehicleParams& vehicle, const AttitudeControllerParams& params)
    : params_(params), inertia_B_(vehicle.inertia_B_kgm2), mixer_(vehicle) {}

Eigen::Vector3d AttitudeController::torque_B(const AttitudeThrustCommand& cmd, const State& x) const {
  const Eigen::Matrix3d R = x.q_W_B.normalized().toRotationMatrix();
  const double yaw = std::atan2(R(1, 0), R(0, 0));
  // Desired attitude: commanded roll/pitch (ZYX Euler) at the current heading; yaw is rate-controlled.
  const Eigen::Matrix3d R_des = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                                 Eigen::AngleAxisd(cmd.pitch_rad, Eigen::Vector3d::UnitY()) *
                                 Eigen::AngleAxisd(cmd.roll_rad, Eigen::Vector3d::UnitX()))
                                    .toRotationMatrix();
  const Eigen::Matrix3d E = R_des.transpose() * R - R.transpose() * R_des;
  const Eigen::Vector3d e_R(0.5 * E(2, 1), 0.5 * E(0, 2), 0.5 * E(1, 0));  // vee(), sin(angle) for small errors

  Eigen::Vector3d w_cmd_B = R.transpose() * Eigen::Vector3d(0.0, 0.0, cmd.yaw_rate_rad_s);  // world-z yaw rate
  for (int i = 0; i < 2; ++i) {
    w_cmd_B(i) += std::clamp(-params_.angle_gain_rp_1_s * e_R(i), -params_.max_rate_rp_rad_s, params_.max_rate_rp_rad_s);
  }
  const Eigen::Vector3d k_rate(params_.rate_gain_rp_1_s, params_.rate_gain_rp_1_s, params_.rate_gain_yaw_1_s);
  const Eigen::Vector3d alpha_B = k_rate.cwiseProduct(w_cmd_B - x.w_B);
  return inertia_B_ * alpha_B + x.w_B.cross(inertia_B_ * x.w_B);
}

RotorVector AttitudeController::rotor_speeds(const AttitudeThrustCommand& cmd, const State& x) const {
  if (!(cmd.thrust_n > 0.0)) {
    // Disarmed: no thrust means the motors stop, not that they fight for attitude at idle.
    return RotorVector::Zero(mixer_.allocation().cols());
  }
  return mixer_.rotor_speeds(cmd.thrust_n, torque_B(cmd, x));
}

}  // namespace edgefly::vehicle
