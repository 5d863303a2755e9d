// Synthetic flights for the identification tests: the MPC's own model (Eq. 1, forward Euler) with
// known parameters flown by a velocity-tracking controller plus a random step excitation on every
// input, recorded like edgefly-recorder does (odometry at 100 Hz with noise, the applied commands).
#pragma once

#include <edgefly/identify/recording.hpp>
#include <edgefly/mpc/model.hpp>
#include <edgefly/mpc/params.hpp>

#include <algorithm>
#include <cmath>
#include <random>

namespace edgefly::identify::test {

struct FlightSpec {
  double duration_s = 30.0;
  double odometry_dt_s = 0.01;    // [s] nominal odometry period
  double jitter_s = 0.0;          // [s] uniform +- jitter of each odometry period
  double substep_s = 0.01;        // [s] Euler step of the simulated plant
  double command_delay_s = 0.0;   // [s] a command stamped t_k acts from t_k + delay
  double noise_velocity_mps = 0.002;  // 1-sigma white noise on the recorded velocity
  double noise_attitude_rad = 0.0005; // ... on the recorded roll, pitch
  unsigned seed = 7;
};

/// Parameters different enough from the defaults that a fit which does nothing fails the 5% test.
inline mpc::Params true_params() {
  mpc::Params p;
  p.drag_coefficients_1ps = {0.15, 0.25, 0.10};
  p.roll_gain = 0.9;
  p.pitch_gain = 1.1;
  p.roll_time_constant_s = 0.15;
  p.pitch_time_constant_s = 0.12;
  p.thrust_scale = 0.92;
  return p;
}

/// Flies `truth` for spec.duration_s and records it. The vehicle starts hovering at 2 m.
inline Recording simulate_flight(const mpc::Params& truth, const FlightSpec& spec) {
  using namespace edgefly::mpc;
  Model model = Model::from(truth);
  std::mt19937 rng(spec.seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::uniform_real_distribution<double> u11(-1.0, 1.0);
  StateVec x = StateVec::Zero();
  x[kPz] = 2.0;
  double yaw = 0.0;
  // Random steps of the excitation, held for 0.1..0.5 s (broad band up to ~5 Hz).
  double exc[3] = {0, 0, 0}, next_change_s = 0.0;
  Recording rec;
  rec.source = "simulated";
  // Commands applied so far, each from its start time: (start_s, input). The plant plays them back
  // with the delay, exactly as the aligner assumes.
  std::vector<std::pair<double, InputVec>> applied;
  double t = 0.0;
  while (t < spec.duration_s) {
    // 1. Record odometry (with noise).
    OdometryRow o;
    o.t_s = t;
    for (int i = 0; i < 3; ++i) {
      o.p_W[i] = x[kPx + i];
      o.v_W[i] = x[kVx + i] + spec.noise_velocity_mps * n01(rng);
    }
    o.roll_rad = x[kRoll] + spec.noise_attitude_rad * n01(rng);
    o.pitch_rad = x[kPitch] + spec.noise_attitude_rad * n01(rng);
    o.yaw_rad = yaw;
    rec.odometry.push_back(o);

    // 2. Command: track a slowly varying velocity around the start point, plus the excitation.
    const Eigen::Vector3d v_des(0.8 * std::sin(0.5 * t), 0.8 * std::sin(0.37 * t + 1.0), 0.3 * std::sin(0.6 * t));
    const Eigen::Vector3d p_err = Eigen::Vector3d(0, 0, 2.0) - x.segment<3>(kPx);
    const Eigen::Vector3d a_des = 2.0 * (v_des - x.segment<3>(kVx)) + 0.5 * p_err;
    const Eigen::Vector3d t_W = a_des + Eigen::Vector3d(0, 0, kGravity_mps2);
    const double tx_y = std::cos(yaw) * t_W.x() + std::sin(yaw) * t_W.y();
    const double ty_y = -std::sin(yaw) * t_W.x() + std::cos(yaw) * t_W.y();
    if (t >= next_change_s) {
      exc[0] = 1.5 * u11(rng);
      exc[1] = 0.08 * u11(rng);
      exc[2] = 0.08 * u11(rng);
      next_change_s = t + 0.1 + 0.4 * (0.5 + 0.5 * u11(rng));
    }
    CommandRow c;
    c.t_s = t;
    c.thrust_mps2 = std::clamp(t_W.norm() + exc[0], 4.0, 16.0);
    c.pitch_rad = std::clamp(std::atan2(tx_y, t_W.z()) + exc[1], -0.5, 0.5);
    c.roll_rad = std::clamp(std::atan2(-ty_y, std::hypot(tx_y, t_W.z())) + exc[2], -0.5, 0.5);
    c.yaw_rate_rad_s = 0.4 * std::sin(0.2 * t);
    rec.commands.push_back(c);
    applied.emplace_back(t + spec.command_delay_s, InputVec(c.thrust_mps2, c.roll_rad, c.pitch_rad));

    // 3. Fly to the next odometry sample with the command in effect at each substep.
    const double dt = spec.odometry_dt_s + spec.jitter_s * u11(rng);
    const int m = std::max(1, static_cast<int>(std::lround(dt / spec.substep_s)));
    for (int s = 0; s < m; ++s) {
      const double ts = t + s * dt / m;
      InputVec u(kGravity_mps2 / truth.thrust_scale, 0.0, 0.0);  // hover before the first delayed command
      for (const auto& a : applied)
        if (a.first <= ts + 1e-12) u = a.second;
      model.set_yaw(yaw);
      x = model.step(x, u, dt / m);
      yaw += dt / m * c.yaw_rate_rad_s;
    }
    t += dt;
    if (applied.size() > 64) applied.erase(applied.begin(), applied.begin() + 32);
  }
  return rec;
}

}  // namespace edgefly::identify::test
