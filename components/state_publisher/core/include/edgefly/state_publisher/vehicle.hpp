// The simulated vehicle as the state_publisher node drives it: validated attitude/thrust commands
// in, an onboard attitude controller and RK4 rigid-body physics at the sim rate, odometry (with
// optional seeded noise) out. Replaces Gazebo + RotorS of the paper. No DDS, no clock: the node
// calls apply() on each command and advance(dt) on its timer.
#pragma once

#include "edgefly/common/params.hpp"
#include "edgefly/common/types.hpp"
#include "edgefly/state_publisher/attitude_controller.hpp"
#include "edgefly/state_publisher/command_validation.hpp"
#include "edgefly/state_publisher/multirotor_dynamics.hpp"
#include "edgefly/state_publisher/vehicle_params.hpp"
#include "edgefly/state_publisher/wind.hpp"

#include <cstdint>
#include <random>
#include <stdexcept>
#include <vector>

namespace edgefly::vehicle {

/// Odometry noise, white Gaussian per sample; all zero = exact state.
struct OdometryNoiseParams {
  double position_std_m = 0.0;
  double velocity_std_mps = 0.0;
  double attitude_std_rad = 0.0;  // per axis of a small body-frame rotation
  double rate_std_rad_s = 0.0;
  int seed = 2;
};

/// Simulation settings (the vehicle's physics comes from the URDF). Keys are bound under "sim.".
struct SimParams {
  double rate_hz = 1000.0;                          // internal RK4 + attitude controller rate
  std::vector<double> initial_p_W = {0.0, 0.0, 0.0};  // [m] start position, world (z = 0: on the ground)
  double initial_yaw_rad = 0.0;
  bool start_hovering = false;  // start airborne at hover rotor speeds holding a hover command
  double gravity_mps2 = kGravity_mps2;
  bool rotor_drag = true;
  bool body_drag = true;
  bool ground_contact = true;
  WindParams wind;
  OdometryNoiseParams noise;
  double max_roll_pitch_cmd_rad = 0.6;   // commands beyond are dropped (MPC limits are tighter)
  double max_yaw_rate_cmd_rad_s = 3.0;
  AttitudeControllerParams attitude;
};

/// Declares every SimParams key (default, range, help) and the cross-field rules in `table`.
void bind(params::Table& table, SimParams& sim);
/// Declares the URDF options: urdf.base_link, urdf.rotor_prefix.
void bind(params::Table& table, UrdfOptions& urdf);

class Vehicle {
 public:
  /// Throws std::invalid_argument naming the key when `sim` is out of range, UrdfError-style
  /// messages when `vehicle` is not physical.
  Vehicle(const VehicleParams& vehicle, const SimParams& sim);

  /// Takes a command; false (and counted) when rejected, the last valid command stays held.
  bool apply(const AttitudeThrustCommand& cmd);

  /// Runs physics and the attitude controller for dt_s [s] in substeps of 1/rate_hz (the
  /// remainder carries over). Non-finite or negative dt_s is ignored and counted.
  void advance(double dt_s);

  /// The current state as odometry, noise applied, stamped `stamp_ns`.
  OdometrySample odometry(TimeNs stamp_ns);
  /// The current state exactly (no noise, no draw from the noise generator), stamped `stamp_ns`.
  OdometrySample true_odometry(TimeNs stamp_ns) const;

  const State& state() const { return state_; }
  const RejectCounters& rejected() const { return rejected_; }
  const AttitudeThrustCommand& held_command() const { return command_; }
  const VehicleParams& vehicle() const { return dynamics_.vehicle(); }
  const CommandLimits& limits() const { return limits_; }
  const AttitudeController& controller() const { return controller_; }
  const Eigen::Vector3d& wind_W() const { return wind_.wind_W(); }
  /// Simulated time advanced so far [ns] (whole substeps).
  TimeNs sim_time_ns() const { return sim_time_ns_; }
  /// Substeps whose result was non-finite and was thrown away (should stay 0).
  std::uint64_t state_resets() const { return state_resets_; }
  /// advance() calls ignored because dt_s was non-finite or negative.
  std::uint64_t bad_dt() const { return bad_dt_; }
  bool landed() const { return state_.landed; }

 private:
  SimParams sim_;
  MultirotorDynamics dynamics_;
  AttitudeController controller_;
  CommandLimits limits_;
  WindModel wind_;
  State state_;
  AttitudeThrustCommand command_;
  RejectCounters rejected_;
  TimeNs substep_ns_ = 1'000'000;
  TimeNs sim_time_ns_ = 0;
  double pending_s_ = 0.0;
  std::uint64_t state_resets_ = 0;
  std::uint64_t bad_dt_ = 0;
  std::mt19937_64 noise_rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
};

}  // namespace edgefly::vehicle
