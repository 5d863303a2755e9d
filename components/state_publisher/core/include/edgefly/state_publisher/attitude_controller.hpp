// The vehicle's onboard low-level flight controller (what the autopilot does under the MPC):
// roll/pitch/yaw-rate/thrust command -> body torques (SO(3) attitude P, body-rate P with
// gyroscopic feed-forward) -> rotor speeds through the allocation matrix of the URDF rotor layout.
// Tuned so roll/pitch follow phi' = (K phi_ref - phi)/tau with K ~ 1, tau ~ 0.1 s (the MPC's model,
// see docs/vehicle.md for the measured values).
#pragma once

#include "edgefly/common/types.hpp"
#include "edgefly/state_publisher/multirotor_dynamics.hpp"
#include "edgefly/state_publisher/vehicle_params.hpp"

#include <Eigen/Core>

namespace edgefly::vehicle {

struct AttitudeControllerParams {
  double angle_gain_rp_1_s = 10.0;  // [1/s] roll/pitch error -> rate command; ~1/tau of the closed loop
  double rate_gain_rp_1_s = 60.0;   // [1/s] roll/pitch rate error -> angular acceleration (inner loop)
  double rate_gain_yaw_1_s = 8.0;   // [1/s] yaw rate error -> angular acceleration
  double max_rate_rp_rad_s = 6.0;   // [rad/s] clamp of the commanded roll/pitch rate
};

/// Maps collective thrust and body torques to rotor speeds: u = A^+ [T; tau], w = sqrt(u).
class Mixer {
 public:
  using Allocation = Eigen::Matrix<double, 4, Eigen::Dynamic, Eigen::ColMajor, 4, kMaxRotors>;
  using AllocationInv = Eigen::Matrix<double, Eigen::Dynamic, 4, Eigen::ColMajor, kMaxRotors, 4>;

  explicit Mixer(const VehicleParams& vehicle);

  /// Rotor speeds [rad/s] in [0, max] for thrust [N] and torque_B [N m]. When a rotor would saturate,
  /// yaw torque is scaled down first (roll/pitch keep the vehicle upright), then speeds are clamped.
  RotorVector rotor_speeds(double thrust_n, const Eigen::Vector3d& torque_B) const;

  /// Rows: thrust, roll, pitch, yaw torque per unit of squared rotor speed.
  const Allocation& allocation() const { return A_; }
  const AllocationInv& allocation_pinv() const { return A_pinv_; }

 private:
  Allocation A_;
  AllocationInv A_pinv_;
  double max_speed_sq_ = 0.0;
};

class AttitudeController {
 public:
  AttitudeController(const VehicleParams& vehicle, const AttitudeControllerParams& params);

  /// Body torque [N m] that tracks `cmd` (roll/pitch ZYX Euler, yaw rate) from state `x`.
  Eigen::Vector3d torque_B(const AttitudeThrustCommand& cmd, const State& x) const;

  /// Rotor speed commands [rad/s]; thrust_n == 0 disarms (all rotors to 0).
  RotorVector rotor_speeds(const AttitudeThrustCommand& cmd, const State& x) const;

  const Mixer& mixer() const { return mixer_; }

 private:
  AttitudeControllerParams params_;
  Eigen::Matrix3d inertia_B_;
  Mixer mixer_;
};

}  // namespace edgefly::vehicle
