// Physics against closed-form answers: the first-order motor lag driving vertical acceleration,
// open-loop rigid-body rotation under a known torque, and ground contact.
#include "edgefly/state_publisher/attitude_controller.hpp"
#include "edgefly/state_publisher/multirotor_dynamics.hpp"
#include "edgefly/state_publisher/vehicle.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

namespace edgefly::vehicle {
namespace {

VehicleParams firefly() { return load_urdf_file(std::string(EDGEFLY_URDF_DIR) + "/firefly.urdf"); }

DynamicsOptions no_drag_no_ground() {
  DynamicsOptions o;
  o.rotor_drag = false;
  o.body_drag = false;
  o.ground_contact = false;
  return o;
}

// Vertical motion of a level vehicle whose n equal rotors go from w0 to w_c with lag tau:
// w(t) = w_c + D e^{-t/tau}, D = w0 - w_c, a(t) = n k_f w(t)^2 / m - g, integrated in closed form.
struct MotorStepSolution {
  double c, w_c, D, tau, g;  // c = n k_f / m
  double v(double t) const {
    const double e1 = 1.0 - std::exp(-t / tau), e2 = 1.0 - std::exp(-2.0 * t / tau);
    return c * (w_c * w_c * t + 2.0 * w_c * D * tau * e1 + D * D * 0.5 * tau * e2) - g * t;
  }
  double z(double t) const {
    const double e1 = 1.0 - std::exp(-t / tau), e2 = 1.0 - std::exp(-2.0 * t / tau);
    return c * (0.5 * w_c * w_c * t * t + 2.0 * w_c * D * tau * (t - tau * e1) + D * D * 0.5 * tau * (t - 0.5 * tau * e2)) -
           0.5 * g * t * t;
  }
};

// Spec: within 2 % of the analytic response; RK4 at 1 kHz is far better, so the bound is tighter.
void check_thrust_step(double thrust_ratio) {
  const VehicleParams p = firefly();
  const MultirotorDynamics dyn(p, no_drag_no_ground());
  const double g = kGravity_mps2;
  const int n = p.rotor_count();
  const double w0 = p.hover_rotor_speed_rad_s(g);
  const double w_c = std::sqrt(thrust_ratio * p.mass_kg * g / (n * p.motor_constant_n_s2));
  State x;
  x.p_W = Eigen::Vector3d(0, 0, 10);
  x.rotor_speed_rad_s = RotorVector::Constant(n, w0);
  const RotorVector cmd = RotorVector::Constant(n, w_c);
  const MotorStepSolution ref{n * p.motor_constant_n_s2 / p.mass_kg, w_c, w0 - w_c,
                              w_c > w0 ? p.time_constant_up_s : p.time_constant_down_s, g};
  const double h = 1e-3;
  double max_rel_v = 0.0, max_rel_z = 0.0;
  for (int k = 1; k <= 1000; ++k) {
    dyn.step(x, cmd, Eigen::Vector3d::Zero(), h);
    const double t = k * h;
    if (t >= 0.05) {  // relative error is meaningless while the reference is still ~0
      max_rel_v = std::max(max_rel_v, std::abs(x.v_W.z() - ref.v(t)) / std::abs(ref.v(t)));
      max_rel_z = std::max(max_rel_z, std::abs(x.p_W.z() - 10.0 - ref.z(t)) / std::abs(ref.z(t)));
    }
    ASSERT_NEAR(x.rotor_speed_rad_s(0), w_c + (w0 - w_c) * std::exp(-t / ref.tau), 1e-6 * w0);
  }
  std::printf("[ measured ] thrust step to %.2f m g: max relative error v_z %.2e, z %.2e (spec 2e-2)\n", thrust_ratio,
              max_rel_v, max_rel_z);
  EXPECT_LT(max_rel_v, 1e-4) << "thrust ratio " << thrust_ratio;
  EXPECT_LT(max_rel_z, 1e-4) << "thrust ratio " << thrust_ratio;
  EXPECT_NEAR(x.p_W.x(), 0.0, 1e-12);
  EXPECT_NEAR(x.v_W.y(), 0.0, 1e-12);
  // The step really moved the vehicle (a test that cannot fail is a defect).
  EXPECT_GT(std::abs(x.v_W.z()), 1.0);
}

TEST(Dynamics, ThrustStepUpMatchesFirstOrderMotorSolution) { check_thrust_step(1.4); }
TEST(Dynamics, ThrustStepDownMatchesFirstOrderMotorSolution) { check_thrust_step(0.6); }

TEST(Dynamics, RollTorqueGivesAngularAccelerationTauOverI) {
  const VehicleParams p = firefly();
  const MultirotorDynamics dyn(p, no_drag_no_ground());
  const Mixer mixer(p);
  const double tau_x = 0.05;  // [N m]
  State x;
  // Rotors already at the speeds that give (m g, tau_x, 0, 0): no lag transient, constant torque.
  x.rotor_speed_rad_s = mixer.rotor_speeds(p.mass_kg * kGravity_mps2, Eigen::Vector3d(tau_x, 0, 0));
  const RotorVector cmd = x.rotor_speed_rad_s;
  const Wrench f = dyn.wrench(cmd, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  ASSERT_NEAR(f.torque_B.x(), tau_x, 1e-12);
  ASSERT_NEAR(f.torque_B.tail<2>().norm(), 0.0, 1e-12);
  const double alpha = tau_x / p.inertia_B_kgm2(0, 0);
  const double h = 1e-3;
  for (int k = 1; k <= 400; ++k) {
    dyn.step(x, cmd, Eigen::Vector3d::Zero(), h);
    const double t = k * h;
    // Rotation about a principal axis: w x I w = 0, so p = alpha t and roll = alpha t^2 / 2.
    ASSERT_NEAR(x.w_B.x(), alpha * t, 0.02 * alpha * t);
    ASSERT_NEAR(euler_zyx_rad(x.q_W_B).x(), 0.5 * alpha * t * t, 0.02 * 0.5 * alpha * t * t);
  }
  EXPECT_NEAR(x.w_B.x(), alpha * 0.4, 1e-9);
  EXPECT_NEAR(euler_zyx_rad(x.q_W_B).x(), 0.5 * alpha * 0.16, 1e-9);
  EXPECT_NEAR(x.w_B.y(), 0.0, 1e-12);
  EXPECT_NEAR(x.w_B.z(), 0.0, 1e-12);
}

TEST(Dynamics, SpinDifferenceGivesYawAccelerationFromMomentConstant) {
  // By hand: ccw rotors (0,2,4) at w+d, cw at w-d. Their hubs sum to zero per spin group, so only
  // yaw torque remains: tau_z = -k_m k_f * 3 ((w+d)^2 - (w-d)^2) = -12 k_m k_f w d.
  const VehicleParams p = firefly();
  const MultirotorDynamics dyn(p, no_drag_no_ground());
  const double w = 500.0, d = 40.0;
  State x;
  x.rotor_speed_rad_s.resize(6);
  for (int i = 0; i < 6; ++i) x.rotor_speed_rad_s(i) = i % 2 == 0 ? w + d : w - d;
  const RotorVector cmd = x.rotor_speed_rad_s;
  const double tau_z = -12.0 * p.moment_constant_m * p.motor_constant_n_s2 * w * d;
  const double alpha = tau_z / p.inertia_B_kgm2(2, 2);
  for (int k = 0; k < 300; ++k) dyn.step(x, cmd, Eigen::Vector3d::Zero(), 1e-3);
  EXPECT_NEAR(x.w_B.z(), alpha * 0.3, 0.02 * std::abs(alpha * 0.3));
  EXPECT_NEAR(euler_zyx_rad(x.q_W_B).z(), 0.5 * alpha * 0.09, 0.02 * std::abs(0.5 * alpha * 0.09));
  EXPECT_NEAR(x.w_B.head<2>().norm(), 0.0, 1e-9);
  EXPECT_LT(alpha, 0.0);  // more ccw rotor speed turns the body cw
}

TEST(Dynamics, GyroscopicCouplingFollowsEulerEquations) {
  // Torque-free spin about a non-principal direction: I w must be conserved in inertial space
  // and kinetic energy w' I w constant; a wrong sign of w x I w breaks both.
  const VehicleParams p = firefly();
  DynamicsOptions o = no_drag_no_ground();
  o.gravity_mps2 = 0.0;
  const MultirotorDynamics dyn(p, o);
  State x;
  x.w_B = Eigen::Vector3d(2.0, 0.5, 3.0);
  x.rotor_speed_rad_s = RotorVector::Zero(6);
  const Eigen::Matrix3d& I = p.inertia_B_kgm2;
  const Eigen::Vector3d L0_W = I * x.w_B;
  const double E0 = x.w_B.dot(I * x.w_B);
  for (int k = 0; k < 2000; ++k) dyn.step(x, x.rotor_speed_rad_s, Eigen::Vector3d::Zero(), 1e-3);
  EXPECT_NEAR((x.q_W_B * (I * x.w_B) - L0_W).norm(), 0.0, 1e-8);
  EXPECT_NEAR(x.w_B.dot(I * x.w_B), E0, 1e-8);
  EXPECT_GT((x.w_B - Eigen::Vector3d(2.0, 0.5, 3.0)).norm(), 0.1);  // the rates did change
}

TEST(Dynamics, BodyDragDecaysVelocityExponentially) {
  const VehicleParams p = firefly();
  DynamicsOptions o = no_drag_no_ground();
  o.body_drag = true;
  o.gravity_mps2 = 0.0;
  const MultirotorDynamics dyn(p, o);
  State x;
  x.v_W = Eigen::Vector3d(3.0, 0.0, 0.0);
  x.rotor_speed_rad_s = RotorVector::Zero(6);
  for (int k = 0; k < 1000; ++k) dyn.step(x, x.rotor_speed_rad_s, Eigen::Vector3d::Zero(), 1e-3);
  EXPECT_NEAR(x.v_W.x(), 3.0 * std::exp(-p.body_drag_n_s_m.x() / p.mass_kg * 1.0), 1e-9);
  // Wind: air moving with the vehicle means no drag.
  State y;
  y.v_W = Eigen::Vector3d(3.0, 0.0, 0.0);
  y.rotor_speed_rad_s = RotorVector::Zero(6);
  for (int k = 0; k < 1000; ++k) dyn.step(y, y.rotor_speed_rad_s, Eigen::Vector3d(3.0, 0.0, 0.0), 1e-3);
  EXPECT_NEAR(y.v_W.x(), 3.0, 1e-12);
}

TEST(Dynamics, RotorDragOpposesInPlaneAirspeed) {
  const VehicleParams p = firefly();
  DynamicsOptions o;
  o.body_drag = false;
  const MultirotorDynamics dyn(p, o);
  const RotorVector w = RotorVector::Constant(6, 500.0);
  const Wrench f = dyn.wrench(w, Eigen::Vector3d(2.0, 0.0, 0.0), Eigen::Vector3d::Zero());
  EXPECT_NEAR(f.force_B.x(), -6.0 * 500.0 * p.rotor_drag_coefficient * 2.0, 1e-12);
  EXPECT_NEAR(f.force_B.z(), 6.0 * p.motor_constant_n_s2 * 500.0 * 500.0, 1e-9);
}

TEST(Dynamics, LandingStopsAtGroundAndTakeoffLeavesIt) {
  const VehicleParams p = firefly();
  SimParams sim;
  sim.initial_p_W = {0.0, 0.0, 2.0};
  sim.start_hovering = true;
  Vehicle v(p, sim);
  AttitudeThrustCommand down;
  down.thrust_n = 0.8 * p.mass_kg * kGravity_mps2;
  ASSERT_TRUE(v.apply(down));
  double min_z = 1e9;
  bool touched = false;
  for (int k = 0; k < 4000 && !touched; ++k) {  // free fall at 0.2 g reaches the ground in ~1.4 s
    v.advance(1e-3);
    min_z = std::min(min_z, v.state().p_W.z());
    touched = v.landed();
  }
  ASSERT_TRUE(touched);
  EXPECT_EQ(min_z, 0.0);  // never below the ground
  EXPECT_EQ(v.state().p_W.z(), 0.0);
  EXPECT_EQ(v.state().v_W.norm(), 0.0);
  // Resting with thrust below weight for a while: stays at z = 0.
  for (int k = 0; k < 1000; ++k) v.advance(1e-3);
  EXPECT_TRUE(v.landed());
  EXPECT_EQ(v.state().p_W.z(), 0.0);
  // Disarm on the ground: rotors spin down with the down time constant.
  AttitudeThrustCommand off;
  ASSERT_TRUE(v.apply(off));
  for (int k = 0; k < 500; ++k) v.advance(1e-3);  // 20 time constants
  EXPECT_LT(v.state().rotor_speed_rad_s.maxCoeff(), 1e-3);
  EXPECT_TRUE(v.landed());
  // Take off again.
  AttitudeThrustCommand up;
  up.thrust_n = 1.3 * p.mass_kg * kGravity_mps2;
  ASSERT_TRUE(v.apply(up));
  for (int k = 0; k < 1000; ++k) v.advance(1e-3);
  EXPECT_FALSE(v.landed());
  EXPECT_GT(v.state().p_W.z(), 0.3);
}

TEST(Dynamics, StartOnTheGroundStaysThereWhenDisarmed) {
  const VehicleParams p = firefly();
  Vehicle v(p, SimParams{});
  EXPECT_TRUE(v.landed());
  for (int k = 0; k < 100; ++k) v.advance(0.01);
  EXPECT_EQ(v.state().p_W.z(), 0.0);
  EXPECT_EQ(v.state().v_W.norm(), 0.0);
  EXPECT_EQ(v.sim_time_ns(), s_to_ns(1.0));
}

}  // namespace
}  // namespace edgefly::vehicle
