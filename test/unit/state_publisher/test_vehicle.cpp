// The Vehicle as the node drives it: hover without drift, command admission (counted by reason,
// last valid command held), a 10 000-command robustness sweep, seeded noise/wind and the schema.
#include "edgefly/state_publisher/vehicle.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

namespace edgefly::vehicle {
namespace {

VehicleParams firefly() { return load_urdf_file(std::string(EDGEFLY_URDF_DIR) + "/firefly.urdf"); }
VehicleParams quad() { return load_urdf_file(std::string(EDGEFLY_URDF_DIR) + "/quadrotor.urdf"); }

SimParams hovering_at(double z_m) {
  SimParams s;
  s.initial_p_W = {1.0, -2.0, z_m};
  s.initial_yaw_rad = 0.7;
  s.start_hovering = true;
  return s;
}

void expect_hover_without_drift(const VehicleParams& p) {
  Vehicle v(p, hovering_at(5.0));
  AttitudeThrustCommand hover;
  hover.thrust_n = p.mass_kg * kGravity_mps2;
  ASSERT_TRUE(v.apply(hover));
  const Eigen::Vector3d p0 = v.state().p_W;
  const Eigen::Vector3d rpy0 = euler_zyx_rad(v.state().q_W_B);
  double max_dp = 0.0, max_da = 0.0;
  for (int k = 0; k < 600; ++k) {  // 60 s in node-sized ticks of 100 ms
    v.advance(0.1);
    max_dp = std::max(max_dp, (v.state().p_W - p0).norm());
    const Eigen::Vector3d rpy = euler_zyx_rad(v.state().q_W_B);
    max_da = std::max({max_da, std::abs(rpy.x() - rpy0.x()), std::abs(rpy.y() - rpy0.y()),
                       std::abs(wrap_pi(rpy.z() - rpy0.z()))});
  }
  EXPECT_EQ(v.sim_time_ns(), s_to_ns(60.0));
  EXPECT_LT(max_dp, 1e-3) << p.name;
  EXPECT_LT(max_da, 1e-6) << p.name;
  EXPECT_FALSE(v.landed());
  EXPECT_EQ(v.state_resets(), 0u);
  std::printf("[ measured ] %s hover 60 s: max position drift %.2e m, max attitude drift %.2e rad\n", p.name.c_str(),
              max_dp, max_da);
}

TEST(Vehicle, HoversWithoutDriftFor60sFirefly) { expect_hover_without_drift(firefly()); }
TEST(Vehicle, HoversWithoutDriftFor60sQuadrotor) { expect_hover_without_drift(quad()); }

TEST(Vehicle, RejectsBadCommandsByReasonAndHoldsTheLastValid) {
  const VehicleParams p = firefly();
  Vehicle v(p, hovering_at(3.0));
  AttitudeThrustCommand good;
  good.thrust_n = 15.0;
  good.roll_rad = 0.1;
  ASSERT_TRUE(v.apply(good));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  AttitudeThrustCommand c = good;
  c.pitch_rad = nan;
  EXPECT_FALSE(v.apply(c));
  c = good;
  c.thrust_n = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(v.apply(c));
  c = good;
  c.thrust_n = -0.01;
  EXPECT_FALSE(v.apply(c));
  c = good;
  c.thrust_n = v.limits().max_thrust_n * 1.0001;
  EXPECT_FALSE(v.apply(c));
  c = good;
  c.roll_rad = -0.61;
  EXPECT_FALSE(v.apply(c));
  c = good;
  c.yaw_rate_rad_s = 3.01;
  EXPECT_FALSE(v.apply(c));
  EXPECT_EQ(v.rejected().non_finite, 2u);
  EXPECT_EQ(v.rejected().thrust_out_of_range, 2u);
  EXPECT_EQ(v.rejected().roll_pitch_out_of_range, 1u);
  EXPECT_EQ(v.rejected().yaw_rate_out_of_range, 1u);
  EXPECT_EQ(v.rejected().total(), 6u);
  EXPECT_EQ(v.held_command().thrust_n, 15.0);
  EXPECT_EQ(v.held_command().roll_rad, 0.1);
  // Limits themselves are flyable.
  c = good;
  c.thrust_n = v.limits().max_thrust_n;
  c.roll_rad = 0.6;
  c.pitch_rad = -0.6;
  c.yaw_rate_rad_s = -3.0;
  EXPECT_TRUE(v.apply(c));
  c.thrust_n = 0.0;
  EXPECT_TRUE(v.apply(c));
  EXPECT_EQ(v.rejected().total(), 6u);
  EXPECT_STREQ(to_string(RejectReason::kYawRateOutOfRange), "yaw_rate_out_of_range");
}

TEST(Vehicle, DisarmSpinsRotorsDownAndFalls) {
  const VehicleParams p = firefly();
  Vehicle v(p, hovering_at(20.0));
  AttitudeThrustCommand off;  // thrust 0
  ASSERT_TRUE(v.apply(off));
  v.advance(0.5);  // 20 motor-down time constants
  EXPECT_LT(v.state().rotor_speed_rad_s.maxCoeff(), 1e-3);
  EXPECT_LT(v.state().v_W.z(), -3.0);
}

TEST(Vehicle, NeverIntegratesNanUnder10000RandomCommands) {
  const VehicleParams p = firefly();
  SimParams sim = hovering_at(10.0);
  sim.wind.gust_std_mps = 1.0;
  sim.noise.position_std_m = 0.01;
  Vehicle v(p, sim);
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const double max_t = v.limits().max_thrust_n;
  RejectCounters expected;
  const auto field = [](AttitudeThrustCommand& c, int i) -> double& {
    return i == 0 ? c.thrust_n : i == 1 ? c.roll_rad : i == 2 ? c.pitch_rad : c.yaw_rate_rad_s;
  };
  for (int k = 0; k < 10000; ++k) {
    AttitudeThrustCommand c;
    c.thrust_n = u01(rng) * max_t;
    c.roll_rad = (2.0 * u01(rng) - 1.0) * 0.6;
    c.pitch_rad = (2.0 * u01(rng) - 1.0) * 0.6;
    c.yaw_rate_rad_s = (2.0 * u01(rng) - 1.0) * 3.0;
    const int kind = static_cast<int>(u01(rng) * 6.0);
    const int f = static_cast<int>(u01(rng) * 4.0);
    const RejectReason out_of_range = f == 0   ? RejectReason::kThrustOutOfRange
                                      : f == 3 ? RejectReason::kYawRateOutOfRange
                                               : RejectReason::kRollPitchOutOfRange;
    switch (kind) {
      case 0: field(c, f) = nan; expected.count(RejectReason::kNonFinite); break;
      case 1: field(c, f) = u01(rng) < 0.5 ? inf : -inf; expected.count(RejectReason::kNonFinite); break;
      case 2: field(c, f) = (u01(rng) < 0.5 ? 1.0 : -1.0) * 1e300; expected.count(out_of_range); break;
      case 3: {  // just outside the limit
        const double lim = f == 0 ? max_t : f == 3 ? 3.0 : 0.6;
        field(c, f) = f == 0 && u01(rng) < 0.5 ? -1e-6 : (u01(rng) < 0.5 ? 1.0 : -1.0) * lim * 1.001;
        if (f == 0 && field(c, f) < -1.0) field(c, f) = lim * 1.001;  // thrust: only -eps or above max
        expected.count(out_of_range);
        break;
      }
      default: break;  // valid
    }
    const bool accepted = v.apply(c);
    ASSERT_EQ(accepted, kind >= 4) << "case " << k;
    v.advance(0.002 + 0.018 * u01(rng));
    const State& s = v.state();
    ASSERT_TRUE(s.all_finite()) << "case " << k;
    ASSERT_GE(s.rotor_speed_rad_s.minCoeff(), 0.0);
    ASSERT_LE(s.rotor_speed_rad_s.maxCoeff(), p.max_rot_velocity_rad_s);
    ASSERT_GE(s.p_W.z(), 0.0);
    const OdometrySample o = v.odometry(k);
    ASSERT_TRUE(o.p_W.allFinite() && o.v_W.allFinite() && o.q_W_B.coeffs().allFinite() && o.w_B.allFinite());
  }
  EXPECT_EQ(v.rejected().non_finite, expected.non_finite);
  EXPECT_EQ(v.rejected().thrust_out_of_range, expected.thrust_out_of_range);
  EXPECT_EQ(v.rejected().roll_pitch_out_of_range, expected.roll_pitch_out_of_range);
  EXPECT_EQ(v.rejected().yaw_rate_out_of_range, expected.yaw_rate_out_of_range);
  EXPECT_GT(expected.total(), 5000u);  // the sweep exercised every path
  EXPECT_GT(expected.non_finite, 2000u);
  EXPECT_EQ(v.state_resets(), 0u);
}

TEST(Vehicle, BadDtIsIgnoredAndCounted) {
  Vehicle v(firefly(), hovering_at(1.0));
  const State before = v.state();
  v.advance(std::numeric_limits<double>::quiet_NaN());
  v.advance(-0.1);
  v.advance(std::numeric_limits<double>::infinity());
  EXPECT_EQ(v.bad_dt(), 3u);
  EXPECT_EQ(v.sim_time_ns(), 0);
  EXPECT_EQ(v.state().p_W, before.p_W);
}

TEST(Vehicle, SubstepRemainderCarriesOver) {
  Vehicle v(firefly(), hovering_at(1.0));
  for (int k = 0; k < 10; ++k) v.advance(0.00025);  // quarter substeps at 1 kHz
  EXPECT_EQ(v.sim_time_ns(), 2'000'000);
}

TEST(Vehicle, OdometryNoiseIsSeededWithTheConfiguredStd) {
  SimParams sim = hovering_at(5.0);
  sim.noise.position_std_m = 0.02;
  sim.noise.rate_std_rad_s = 0.1;
  Vehicle a(firefly(), sim), b(firefly(), sim);
  double sum_sq = 0.0;
  const int n = 20000;
  for (int k = 0; k < n; ++k) {
    const OdometrySample oa = a.odometry(k), ob = b.odometry(k);
    ASSERT_EQ(oa.p_W, ob.p_W);  // same seed, same noise
    sum_sq += (oa.p_W - a.state().p_W).squaredNorm();
    EXPECT_EQ(oa.stamp_ns, k);
  }
  EXPECT_NEAR(std::sqrt(sum_sq / (3.0 * n)), 0.02, 0.02 * 0.03);
  // Without noise odometry is the state.
  Vehicle c(firefly(), hovering_at(5.0));
  EXPECT_EQ(c.odometry(0).p_W, c.state().p_W);
  EXPECT_EQ(c.odometry(0).q_W_B.coeffs(), c.state().q_W_B.coeffs());
}

// The ground truth published beside a noisy estimate (state_publisher ground_truth_topic) is the
// state itself, and asking for it draws nothing: the noisy stream is the same with or without it.
TEST(Vehicle, TrueOdometryIsTheStateAndLeavesTheNoiseStreamAlone) {
  SimParams sim = hovering_at(5.0);
  sim.noise.position_std_m = 0.02;
  sim.noise.velocity_std_mps = 0.05;
  sim.noise.attitude_std_rad = 0.01;
  Vehicle a(firefly(), sim), b(firefly(), sim);
  std::size_t noisy = 0;
  for (int k = 0; k < 1000; ++k) {
    const OdometrySample truth = a.true_odometry(k);
    EXPECT_EQ(truth.stamp_ns, k);
    EXPECT_EQ(truth.p_W, a.state().p_W);
    EXPECT_EQ(truth.v_W, a.state().v_W);
    EXPECT_EQ(truth.q_W_B.coeffs(), a.state().q_W_B.coeffs());
    const OdometrySample oa = a.odometry(k), ob = b.odometry(k);
    ASSERT_EQ(oa.p_W, ob.p_W) << "sample " << k << ": the truth consumed noise draws";
    noisy += oa.p_W != truth.p_W;  // positive control: the estimate is noisy
  }
  EXPECT_EQ(noisy, 1000u);
}

TEST(Vehicle, WindGustsAreSeededAndHaveTheConfiguredStd) {
  WindParams w;
  w.mean_W = {2.0, 0.0, 0.0};
  w.gust_std_mps = 0.5;
  w.gust_time_constant_s = 1.0;
  WindModel a(w), b(w);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero(), sum_sq = Eigen::Vector3d::Zero();
  const int n = 400000;  // 4000 correlation times at dt = 10 ms
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector3d wa = a.step(0.01);
    ASSERT_EQ(wa, b.step(0.01));
    sum += wa;
    sum_sq += (wa - Eigen::Vector3d(2.0, 0.0, 0.0)).cwiseAbs2();
  }
  EXPECT_NEAR(sum.x() / n, 2.0, 0.05);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(std::sqrt(sum_sq(i) / n), 0.5, 0.05);
  w.seed = 7;
  WindModel c(w);
  EXPECT_NE(c.step(0.01), WindModel(WindParams{w.mean_W, 0.5, 1.0, 1}).step(0.01));
}

TEST(Vehicle, ConstantWindPushesTheHoveringVehicleDownwind) {
  SimParams sim = hovering_at(5.0);
  sim.wind.mean_W = {3.0, 0.0, 0.0};
  Vehicle v(firefly(), sim);
  AttitudeThrustCommand hover;
  hover.thrust_n = v.vehicle().mass_kg * kGravity_mps2;
  ASSERT_TRUE(v.apply(hover));
  v.advance(2.0);
  EXPECT_GT(v.state().v_W.x(), 0.1);
}

TEST(Vehicle, SchemaDefaultsAreValidAndRangesNameTheKey) {
  SimParams s;
  params::Table t;
  bind(t, s);
  EXPECT_TRUE(t.validate().empty()) << params::join(t.validate());
  const auto keys = t.keys();
  EXPECT_NE(std::find(keys.begin(), keys.end(), "sim.wind.gust_std_mps"), keys.end());
  EXPECT_FALSE(t.set("sim.rate_hz=100").empty() && t.validate().empty());
  const std::string e = params::join(t.validate());
  EXPECT_NE(e.find("sim.rate_hz"), std::string::npos) << e;

  SimParams bad;
  bad.start_hovering = true;  // at z = 0
  EXPECT_THROW(Vehicle(firefly(), bad), std::invalid_argument);
  try {
    Vehicle unused(firefly(), bad);
  } catch (const std::invalid_argument& ex) {
    EXPECT_NE(std::string(ex.what()).find("sim.start_hovering"), std::string::npos) << ex.what();
  }
  SimParams slow;
  slow.attitude.rate_gain_rp_1_s = 20.0;  // < 3 x angle gain
  EXPECT_THROW(Vehicle(firefly(), slow), std::invalid_argument);

  UrdfOptions u;
  params::Table tu;
  bind(tu, u);
  EXPECT_TRUE(tu.validate().empty());
}

TEST(Vehicle, RefusesNonPhysicalParamsBuiltByHand) {
  VehicleParams p = firefly();
  p.mass_kg = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(Vehicle(p, SimParams{}), UrdfError);
  p = firefly();
  p.rotors.clear();
  EXPECT_THROW(Vehicle(p, SimParams{}), UrdfError);
}

}  // namespace
}  // namespace edgefly::vehicle
