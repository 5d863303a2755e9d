// Shared fixtures of the MPC unit tests: a plant that is the MPC model itself, references, problems.
#pragma once

#include <edgefly/mpc/controller.hpp>
#include <edgefly/mpc/model.hpp>
#include <edgefly/mpc/params.hpp>
#include <edgefly/mpc/problem.hpp>

#include <cmath>
#include <functional>
#include <random>
#include <vector>

namespace edgefly::mpc::test {

constexpr double kPi = 3.14159265358979323846;

/// The plant: Eq. 1 forward Euler (the MPC's own model) plus a yaw integrated from the yaw-rate command.
struct Plant {
  Model model;
  StateVec x = StateVec::Zero();
  double yaw_rad = 0.0;
  TimeNs t_ns = 0;

  explicit Plant(const Params& p) : model(Model::from(p)) {}

  OdometrySample odometry() const {
    OdometrySample o;
    o.stamp_ns = t_ns;
    o.p_W = x.segment<3>(kPx);
    o.v_W = x.segment<3>(kVx);
    o.q_W_B = Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()) *
              Eigen::AngleAxisd(x[kPitch], Eigen::Vector3d::UnitY()) *
              Eigen::AngleAxisd(x[kRoll], Eigen::Vector3d::UnitX());
    return o;
  }
  void apply(const PlanStep& s, double dt_s) {
    model.set_yaw(yaw_rad);
    x = model.step(x, InputVec(s.thrust_mps2, s.roll_rad, s.pitch_rad), dt_s);
    yaw_rad = wrap_pi(yaw_rad + dt_s * s.yaw_rate_rad_s);
    t_ns += s_to_ns(dt_s);
  }
};

/// Reference preview of a function of time (seconds) sampled every dt from t0 for `length_s`.
inline ReferencePreview preview(const std::function<ReferenceSample(double)>& f, TimeNs t0_ns, double dt_s,
                                double length_s) {
  ReferencePreview r;
  r.stamp_ns = t0_ns;
  r.dt_s = dt_s;
  const int n = static_cast<int>(std::lround(length_s / dt_s)) + 1;
  for (int i = 0; i < n; ++i) {
    ReferenceSample s = f(ns_to_s(t0_ns) + i * dt_s);
    s.t_ns = t0_ns + s_to_ns(i * dt_s);
    r.samples.push_back(s);
  }
  return r;
}

inline ReferenceSample setpoint(const Eigen::Vector3d& p, double yaw = 0.0) {
  ReferenceSample s;
  s.p_W = p;
  s.yaw_rad = yaw;
  return s;
}

/// The circle of our flights (the paper flies a circle; radius, period and altitude are ours): 2 m, 20 s, 2 m.
inline ReferenceSample circle(double t_s) {
  const double r = 2.0, w = 2.0 * kPi / 20.0;
  ReferenceSample s;
  s.p_W = {r * std::cos(w * t_s), r * std::sin(w * t_s), 2.0};
  s.v_W = {-r * w * std::sin(w * t_s), r * w * std::cos(w * t_s), 0.0};
  s.a_W = {-r * w * w * std::cos(w * t_s), -r * w * w * std::sin(w * t_s), 0.0};
  return s;
}

/// A problem around hover at the origin with the reference at p_ref (held), state x0.
inline ProblemData setpoint_problem(const Params& p, const StateVec& x0, const Eigen::Vector3d& p_ref,
                                    double yaw = 0.0) {
  ProblemData d(p);
  d.model.set_yaw(yaw);
  d.x0 = x0;
  for (auto& xr : d.x_ref) {
    xr.setZero();
    xr.segment<3>(kPx) = p_ref;
  }
  return d;
}

inline StateVec hover_state(const Eigen::Vector3d& p) {
  StateVec x = StateVec::Zero();
  x.segment<3>(kPx) = p;
  return x;
}

}  // namespace edgefly::mpc::test
