// The simulated vehicle: command admission, substepping of controller + physics, NaN guard and
// odometry with seeded noise.
#include "edgefly/state_publisher/vehicle.hpp"

#include <cmath>
#include <string>

namespace edgefly::vehicle {
namespace {

// One advance() longer than this is a caller bug (a clock jump), not a simulation request; it
// would otherwise stall the node for minutes of substeps.
constexpr double kMaxAdvance_s = 3600.0;
// The motor lag is resolved only when a substep is well below its time constant.
constexpr double kMinSubstepsPerMotorTau = 4.0;

const VehicleParams& checked(const VehicleParams& v) {
  const std::vector<std::string> errors = validate(v);
  if (!errors.empty()) throw UrdfError("vehicle parameters not physical:\n  " + params::join(errors));
  return v;
}

const SimParams& checked(const SimParams& s, const VehicleParams& v) {
  SimParams copy = s;
  params::Table table;
  bind(table, copy);
  std::vector<std::string> errors = table.validate();
  const double h_s = 1.0 / s.rate_hz;
  const double tau_s = std::min(v.time_constant_up_s, v.time_constant_down_s);
  if (h_s * kMinSubstepsPerMotorTau > tau_s) {
    errors.push_back("sim.rate_hz: " + std::to_string(s.rate_hz) + " too low for the motor time constant " +
                     std::to_string(tau_s) + " s (needs >= " + std::to_string(kMinSubstepsPerMotorTau / tau_s) + " Hz)");
  }
  if (!errors.empty()) throw std::invalid_argument("simulation parameters invalid:\n" + params::join(errors));
  return s;
}

DynamicsOptions dynamics_options(const SimParams& s) {
  DynamicsOptions o;
  o.gravity_mps2 = s.gravity_mps2;
  o.rotor_drag = s.rotor_drag;
  o.body_drag = s.body_drag;
  o.ground_contact = s.ground_contact;
  return o;
}

}  // namespace

Vehicle::Vehicle(const VehicleParams& vehicle, const SimParams& sim)
    : sim_(checked(sim, checked(vehicle))),
      dynamics_(vehicle, dynamics_options(sim)),
      controller_(vehicle, sim.attitude),
      wind_(sim.wind),
      noise_rng_(static_cast<std::uint64_t>(sim.noise.seed)) {
  limits_.max_thrust_n = vehicle.max_total_thrust_n();
  limits_.max_roll_pitch_rad = sim.max_roll_pitch_cmd_rad;
  limits_.max_yaw_rate_rad_s = sim.max_yaw_rate_cmd_rad_s;
  substep_ns_ = std::max<TimeNs>(1, static_cast<TimeNs>(std::llround(1e9 / sim.rate_hz)));

  state_.p_W = Eigen::Vector3d(sim.initial_p_W[0], sim.initial_p_W[1], sim.initial_p_W[2]);
  state_.q_W_B = Eigen::Quaterniond(Eigen::AngleAxisd(sim.initial_yaw_rad, Eigen::Vector3d::UnitZ()));
  command_ = AttitudeThrustCommand{};  // disarmed until the first valid command
  if (sim.start_hovering) {
    command_.thrust_n = vehicle.mass_kg * sim.gravity_mps2;
    // The mixer's own split, so the first controller step commands exactly the speeds we start at.
    state_.rotor_speed_rad_s = controller_.rotor_speeds(command_, state_);
  } else {
    state_.rotor_speed_rad_s = RotorVector::Zero(vehicle.rotor_count());
  }
  state_.landed = sim.ground_contact && !sim.start_hovering && state_.p_W.z() <= 0.0;
}

bool Vehicle::apply(const AttitudeThrustCommand& cmd) {
  const RejectReason reason = check_command(cmd, limits_);
  if (reason != RejectReason::kNone) {
    rejected_.count(reason);
    return false;
  }
  command_ = cmd;
  return true;
}

void Vehicle::advance(double dt_s) {
  if (!std::isfinite(dt_s) || dt_s < 0.0 || dt_s > kMaxAdvance_s) {
    ++bad_dt_;
    return;
  }
  pending_s_ += dt_s;
  const double h_s = static_cast<double>(substep_ns_) * 1e-9;
  // Half a nanosecond of slack so dt = k/rate does not lose a substep to rounding.
  while (pending_s_ >= h_s - 0.5e-9) {
    const RotorVector w_cmd = controller_.rotor_speeds(command_, state_);
    const Eigen::Vector3d wind_W = wind_.step(h_s);
    const State before = state_;
    dynamics_.step(state_, w_cmd, wind_W, h_s);
    if (!state_.all_finite()) {
      // Cannot happen with validated inputs; if it ever does, never publish or integrate NaN.
      state_ = before;
      ++state_resets_;
    }
    pending_s_ -= h_s;
    sim_time_ns_ += substep_ns_;
  }
}

OdometrySample Vehicle::true_odometry(TimeNs stamp_ns) const {
  OdometrySample o;
  o.stamp_ns = stamp_ns;
  o.p_W = state_.p_W;
  o.v_W = state_.v_W;
  o.q_W_B = state_.q_W_B;
  o.w_B = state_.w_B;
  return o;
}

OdometrySample Vehicle::odometry(TimeNs stamp_ns) {
  OdometrySample o = true_odometry(stamp_ns);
  const OdometryNoiseParams& n = sim_.noise;
  const auto noise3 = [&](double std) {
    return Eigen::Vector3d(std * normal_(noise_rng_), std * normal_(noise_rng_), std * normal_(noise_rng_));
  };
  if (n.position_std_m > 0.0) o.p_W += noise3(n.position_std_m);
  if (n.velocity_std_mps > 0.0) o.v_W += noise3(n.velocity_std_mps);
  if (n.attitude_std_rad > 0.0) {
    const Eigen::Vector3d dtheta = noise3(n.attitude_std_rad);
    const double angle = dtheta.norm();
    if (angle > 0.0) o.q_W_B = (o.q_W_B * Eigen::Quaterniond(Eigen::AngleAxisd(angle, dtheta / angle))).normalized();
  }
  if (n.rate_std_rad_s > 0.0) o.w_B += noise3(n.rate_std_rad_s);
  return o;
}

}  // namespace edgefly::vehicle
