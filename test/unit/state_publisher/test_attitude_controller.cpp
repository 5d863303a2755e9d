// Onboard attitude controller: the mixer inverts the allocation, saturation gives up yaw first,
// and the closed-loop roll/pitch step response is the first-order lag the MPC assumes
// (phi' = (K phi_ref - phi) / tau, K ~ 1, tau ~ 0.1 s), measured by a least-squares fit.
#include "edgefly/state_publisher/attitude_controller.hpp"
#include "edgefly/state_publisher/vehicle.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

namespace edgefly::vehicle {
namespace {

VehicleParams load(const char* name) { return load_urdf_file(std::string(EDGEFLY_URDF_DIR) + "/" + name); }

TEST(AttitudeController, MixerInvertsTheAllocation) {
  for (const char* name : {"firefly.urdf", "quadrotor.urdf"}) {
    const VehicleParams p = load(name);
    const Mixer m(p);
    const Eigen::Vector4d wrench(p.mass_kg * kGravity_mps2 * 1.1, 0.3, -0.2, 0.05);
    const RotorVector w = m.rotor_speeds(wrench(0), wrench.tail<3>());
    const RotorVector u = w.cwiseAbs2();
    const Eigen::Vector4d achieved = m.allocation() * u;
    EXPECT_NEAR((achieved - wrench).norm(), 0.0, 1e-9) << name;
    // Same numbers through the physics model: the mixer and the plant agree on signs.
    const MultirotorDynamics dyn(p, DynamicsOptions{});
    const Wrench f = dyn.wrench(w, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
    EXPECT_NEAR(f.force_B.z(), wrench(0), 1e-9) << name;
    EXPECT_NEAR((f.torque_B - wrench.tail<3>()).norm(), 0.0, 1e-9) << name;
  }
}

TEST(AttitudeController, SaturationScalesYawFirstAndClamps) {
  const VehicleParams p = load("quadrotor.urdf");
  const Mixer m(p);
  const double T = p.mass_kg * kGravity_mps2;
  const RotorVector w = m.rotor_speeds(T, Eigen::Vector3d(0.1, 0.0, 5.0));  // yaw far beyond authority
  const Eigen::Vector4d achieved = m.allocation() * w.cwiseAbs2();
  EXPECT_NEAR(achieved(0), T, 1e-9);
  EXPECT_NEAR(achieved(1), 0.1, 1e-9);
  EXPECT_NEAR(achieved(2), 0.0, 1e-9);
  // As much yaw as the rotors allow, in the asked direction: one rotor pair at 0.
  EXPECT_GT(achieved(3), 0.05);
  EXPECT_LT(achieved(3), 5.0);
  EXPECT_NEAR(w.minCoeff(), 0.0, 1e-6);
  const RotorVector w_max = m.rotor_speeds(1e6, Eigen::Vector3d(100.0, -100.0, 0.0));
  EXPECT_LE(w_max.maxCoeff(), p.max_rot_velocity_rad_s);
  EXPECT_GE(w_max.minCoeff(), 0.0);
}

TEST(AttitudeController, DisarmedCommandStopsRotors) {
  const VehicleParams p = load("firefly.urdf");
  const AttitudeController c(p, AttitudeControllerParams{});
  AttitudeThrustCommand cmd;
  cmd.roll_rad = 0.3;
  State x;
  x.w_B = Eigen::Vector3d(1.0, 0.0, 0.0);
  EXPECT_EQ(c.rotor_speeds(cmd, x).norm(), 0.0);
}

struct FirstOrderFit {
  double K = 0.0, tau_s = 0.0, rms_rel = 0.0;  // rms residual relative to the step size
};

// Least-squares fit of y(t) = K a (1 - exp(-t/tau)) to samples y[k] at t = (k+1) dt: a fine grid
// over tau, K in closed form for each tau.
FirstOrderFit fit_first_order(const std::vector<double>& y, double a, double dt) {
  FirstOrderFit best;
  double best_sse = 1e300;
  for (double tau = 0.02; tau < 0.4; tau += 1e-4) {
    double num = 0.0, den = 0.0;
    for (std::size_t k = 0; k < y.size(); ++k) {
      const double m = a * (1.0 - std::exp(-static_cast<double>(k + 1) * dt / tau));
      num += m * y[k];
      den += m * m;
    }
    const double K = num / den;
    double sse = 0.0;
    for (std::size_t k = 0; k < y.size(); ++k) {
      const double r = K * a * (1.0 - std::exp(-static_cast<double>(k + 1) * dt / tau)) - y[k];
      sse += r * r;
    }
    if (sse < best_sse) {
      best_sse = sse;
      best = {K, tau, std::sqrt(sse / static_cast<double>(y.size())) / std::abs(a)};
    }
  }
  return best;
}

// Closed-loop step of `step_rad` on roll (axis 0) or pitch (axis 1) from hover, sampled at 1 kHz for 1 s.
FirstOrderFit step_response(const char* urdf, int axis, double step_rad, double yaw_rad = 0.0) {
  const VehicleParams p = load(urdf);
  SimParams s;
  s.initial_p_W = {0.0, 0.0, 50.0};
  s.initial_yaw_rad = yaw_rad;
  s.start_hovering = true;
  Vehicle v(p, s);
  AttitudeThrustCommand c;
  c.thrust_n = p.mass_kg * kGravity_mps2;
  (axis == 0 ? c.roll_rad : c.pitch_rad) = step_rad;
  EXPECT_TRUE(v.apply(c));
  std::vector<double> y;
  for (int k = 0; k < 1000; ++k) {
    v.advance(1e-3);
    y.push_back(euler_zyx_rad(v.state().q_W_B)(axis));
  }
  return fit_first_order(y, step_rad, 1e-3);
}

TEST(AttitudeController, RollPitchStepIsFirstOrderWithUnitGainAndTau100ms) {
  for (const char* urdf : {"firefly.urdf", "quadrotor.urdf"}) {
    for (int axis = 0; axis < 2; ++axis) {
      const FirstOrderFit f = step_response(urdf, axis, 0.1);
      std::printf("[ measured ] %s %s step 0.1 rad: K = %.4f, tau = %.4f s, rms residual = %.1f %% of step\n", urdf,
                  axis == 0 ? "roll " : "pitch", f.K, f.tau_s, 100.0 * f.rms_rel);
      EXPECT_NEAR(f.K, 1.0, 0.02) << urdf << " axis " << axis;
      EXPECT_NEAR(f.tau_s, 0.10, 0.008) << urdf << " axis " << axis;
      EXPECT_LT(f.rms_rel, 0.05) << urdf << " axis " << axis;
    }
  }
}

TEST(AttitudeController, StepResponseIsLinearAndHeadingIndependent) {
  const FirstOrderFit small = step_response("firefly.urdf", 0, 0.05);
  const FirstOrderFit large = step_response("firefly.urdf", 0, 0.3);
  const FirstOrderFit yawed = step_response("firefly.urdf", 0, 0.1, 2.0);
  const FirstOrderFit base = step_response("firefly.urdf", 0, 0.1);
  std::printf("[ measured ] firefly roll steps: 0.05 rad tau %.4f s K %.4f | 0.1 rad tau %.4f s | 0.3 rad tau %.4f s K %.4f\n",
              small.tau_s, small.K, base.tau_s, large.tau_s, large.K);
  EXPECT_NEAR(small.tau_s, base.tau_s, 0.02 * base.tau_s);
  EXPECT_NEAR(small.K, base.K, 0.01);
  // A 0.3 rad step asks for more roll torque than the rotors have at hover thrust; the motors
  // saturate for the first ~50 ms, so it is slower, but it still settles with unit gain.
  EXPECT_GT(large.tau_s, base.tau_s);
  EXPECT_LT(large.tau_s, 1.3 * base.tau_s);
  EXPECT_NEAR(large.K, 1.0, 0.02);
  EXPECT_NEAR(yawed.tau_s, base.tau_s, 1e-3);
  EXPECT_NEAR(yawed.K, base.K, 1e-3);
}

TEST(AttitudeController, TracksYawRate) {
  const VehicleParams p = load("firefly.urdf");
  SimParams s;
  s.initial_p_W = {0.0, 0.0, 50.0};
  s.start_hovering = true;
  Vehicle v(p, s);
  AttitudeThrustCommand c;
  c.thrust_n = p.mass_kg * kGravity_mps2;
  c.yaw_rate_rad_s = 1.0;
  ASSERT_TRUE(v.apply(c));
  v.advance(1.5);
  EXPECT_NEAR(v.state().w_B.z(), 1.0, 0.02);
  EXPECT_GT(euler_zyx_rad(v.state().q_W_B).z(), 1.0);  // it turned
  EXPECT_NEAR(euler_zyx_rad(v.state().q_W_B).x(), 0.0, 1e-3);
}

}  // namespace
}  // namespace edgefly::vehicle
