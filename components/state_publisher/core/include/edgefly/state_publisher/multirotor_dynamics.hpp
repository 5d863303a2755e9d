// 6-DOF rigid-body dynamics of a multirotor (the physics that Gazebo + RotorS provided in the
// paper): rotor thrust and reaction moments, first-order motor lag, linear body drag, RotorS-style
// rotor drag, gravity, wind and a flat ground at z = 0. Frames: world W is ENU (z up), body B is
// FLU with its origin at the CoM. Pure functions of (params, state, inputs): no clocks, no I/O.
#pragma once

#include "edgefly/common/types.hpp"
#include "edgefly/state_publisher/vehicle_params.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace edgefly::vehicle {

/// The simulated vehicle's full state.
struct State {
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();              // [m] CoM position, world
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();              // [m/s] CoM velocity, world
  Eigen::Quaterniond q_W_B = Eigen::Quaterniond::Identity();  // body -> world
  Eigen::Vector3d w_B = Eigen::Vector3d::Zero();              // [rad/s] body rates, body frame
  RotorVector rotor_speed_rad_s;                              // [rad/s] >= 0, one per rotor
  bool landed = false;                                        // resting on the ground (z = 0)

  bool all_finite() const;
};

/// Which physical effects are on (tests switch drag off to compare against closed-form answers).
struct DynamicsOptions {
  double gravity_mps2 = kGravity_mps2;
  bool rotor_drag = true;      // RotorS in-plane rotor drag, uses rotor_drag_coefficient
  bool body_drag = true;       // -diag(body_drag) v_air_B
  bool ground_contact = true;  // flat ground at z = 0
};

/// Force and torque on the body from rotors and air, in body axes (gravity and ground excluded).
struct Wrench {
  Eigen::Vector3d force_B = Eigen::Vector3d::Zero();   // [N]
  Eigen::Vector3d torque_B = Eigen::Vector3d::Zero();  // [N m] about the CoM
};

/// Time derivative of the continuous state (p, v, q, w, rotor speeds).
struct StateDot {
  Eigen::Vector3d p_dot_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_dot_W = Eigen::Vector3d::Zero();
  Eigen::Vector4d q_dot = Eigen::Vector4d::Zero();  // (x, y, z, w) of dq/dt
  Eigen::Vector3d w_dot_B = Eigen::Vector3d::Zero();
  RotorVector rotor_dot;
};

class MultirotorDynamics {
 public:
  MultirotorDynamics(const VehicleParams& vehicle, const DynamicsOptions& options);

  /// Wrench at rotor speeds `w_rotor` [rad/s], air-relative body velocity v_air_B [m/s] and rates w_B.
  Wrench wrench(const RotorVector& w_rotor, const Eigen::Vector3d& v_air_B, const Eigen::Vector3d& w_B) const;

  /// dx/dt in free flight, rotor speed commands `w_cmd` [rad/s] and wind `wind_W` [m/s] held.
  StateDot derivative(const State& x, const RotorVector& w_cmd, const Eigen::Vector3d& wind_W) const;

  /// Advances `x` by dt_s with one classical RK4 step (inputs held), then applies ground contact.
  void step(State& x, const RotorVector& w_cmd, const Eigen::Vector3d& wind_W, double dt_s) const;

  const VehicleParams& vehicle() const { return vehicle_; }
  const DynamicsOptions& options() const { return options_; }

 private:
  RotorVector rotor_rate(const RotorVector& w, const RotorVector& w_cmd) const;
  void ground_contact(State& x, const Eigen::Vector3d& wind_W) const;

  VehicleParams vehicle_;
  DynamicsOptions options_;
  Eigen::Matrix3d inertia_inv_B_;
};

}  // namespace edgefly::vehicle
