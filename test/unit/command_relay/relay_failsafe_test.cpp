// Limits and the onboard controller: clamping and rate limits are never exceeded; FALLBACK holds a
// point-mass vehicle at the target; LAND descends at the configured rate and disarms at the ground.
#include "relay_test_support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

namespace edgefly::relay {
namespace {

using test::kMs;

// A point mass whose attitude follows the command instantly: the paper's Eq. 1 without drag.
struct PointMass {
  Eigen::Vector3d p_W, v_W;
  double yaw_rad = 0.0;
  void step(const AttitudeThrustCommand& u, double mass_kg, double dt_s) {
    const Eigen::Matrix3d R = (Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(u.pitch_rad, Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(u.roll_rad, Eigen::Vector3d::UnitX()))
                                  .toRotationMatrix();
    const Eigen::Vector3d a = R.col(2) * (u.thrust_n / mass_kg) - Eigen::Vector3d(0, 0, kGravity_mps2);
    v_W += a * dt_s;
    p_W += v_W * dt_s;
    yaw_rad += u.yaw_rate_rad_s * dt_s;
    if (p_W.z() <= 0.0) {  // the ground
      p_W.z() = 0.0;
      v_W.setZero();
    }
  }
  OdometrySample odom(TimeNs t_ns) const {
    OdometrySample o = test::odom_at(t_ns, p_W, v_W);
    o.q_W_B = Eigen::Quaterniond(Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()));
    return o;
  }
};

MpcCommand hover_command(std::uint64_t seq, TimeNs gen_ns) {
  MpcCommand c = test::nominal_command("mpc-a", seq, gen_ns);
  for (auto& u : c.plan) u = PlanStep{};
  return c;
}

// Flies the relay and the plant: fresh hover commands until commands_until_ms, then nothing.
struct Flight {
  Params params;
  Relay relay;
  PointMass plant;
  std::vector<std::pair<TimeNs, AttitudeThrustCommand>> log;
  std::vector<RelayState> states;
  std::vector<Eigen::Vector3d> p_log, v_log;  // plant state at each tick
  Flight(const Params& p, const Eigen::Vector3d& p0, const Eigen::Vector3d& v0)
      : params(p), relay(p, test::kHost), plant{p0, v0} {}
  void fly(int until_ms, int commands_until_ms) {
    for (int t_ms = 0; t_ms <= until_ms; t_ms += 10) {
      const TimeNs now = t_ms * kMs;
      if (t_ms < commands_until_ms) relay.on_command(hover_command(static_cast<std::uint64_t>(t_ms + 1), now - 20 * kMs), now);
      relay.on_odometry(plant.odom(now), now);
      p_log.push_back(plant.p_W);
      v_log.push_back(plant.v_W);
      const AttitudeThrustCommand u = relay.tick(now);
      log.emplace_back(now, u);
      states.push_back(relay.state());
      // While the MPC flies (and the motors spin up) the vehicle is taken to sit still at p0.
      if (t_ms >= commands_until_ms)
        for (int i = 0; i < 10; ++i) plant.step(u, params.vehicle.mass_kg, 1e-3);
    }
  }
};

void expect_within_limits(const Params& p, const std::vector<std::pair<TimeNs, AttitudeThrustCommand>>& log) {
  const double m = p.vehicle.mass_kg, tol = 1e-9;
  for (std::size_t i = 0; i < log.size(); ++i) {
    const AttitudeThrustCommand& u = log[i].second;
    ASSERT_LE(u.thrust_n, p.vehicle.thrust_max_mps2 * m + tol) << i;
    ASSERT_GE(u.thrust_n, 0.0) << i;
    ASSERT_LE(std::fabs(u.roll_rad), p.vehicle.max_tilt_rad + tol) << i;
    ASSERT_LE(std::fabs(u.pitch_rad), p.vehicle.max_tilt_rad + tol) << i;
    ASSERT_LE(std::fabs(u.yaw_rate_rad_s), p.vehicle.max_yaw_rate_rad_s + tol) << i;
    if (i == 0 || (log[i].second.thrust_n == 0.0)) continue;  // disarmed outputs cut to zero at once
    const double dt = ns_to_s(log[i].first - log[i - 1].first);
    const AttitudeThrustCommand& q = log[i - 1].second;
    ASSERT_LE(std::fabs(u.thrust_n - q.thrust_n), p.vehicle.thrust_rate_mps3 * m * dt + 1e-6) << i;
    ASSERT_LE(std::fabs(u.roll_rad - q.roll_rad), p.vehicle.tilt_rate_rad_s * dt + tol) << i;
    ASSERT_LE(std::fabs(u.pitch_rad - q.pitch_rad), p.vehicle.tilt_rate_rad_s * dt + tol) << i;
  }
}

TEST(CommandRelayLimiter, ClampAndRateLimitAreNeverExceeded) {
  InputLimits L;
  InputLimiter limiter(L);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> wild(-50.0, 50.0), dt(0.0, 0.05);
  PlanStep prev = limiter.last();
  for (int i = 0; i < 20000; ++i) {
    PlanStep target{wild(rng), wild(rng) * 0.1, wild(rng) * 0.1, wild(rng)};
    if (i % 97 == 0) target.roll_rad = std::numeric_limits<double>::quiet_NaN();
    if (i % 89 == 0) target.thrust_mps2 = std::numeric_limits<double>::infinity();
    const double h = dt(rng);
    const PlanStep u = limiter.apply(target, h);
    ASSERT_TRUE(std::isfinite(u.thrust_mps2) && std::isfinite(u.roll_rad) && std::isfinite(u.pitch_rad));
    ASSERT_LE(u.thrust_mps2, L.thrust_max_mps2);
    ASSERT_LE(std::fabs(u.roll_rad), L.max_tilt_rad);
    ASSERT_LE(std::fabs(u.pitch_rad), L.max_tilt_rad);
    ASSERT_LE(std::fabs(u.yaw_rate_rad_s), L.max_yaw_rate_rad_s);
    ASSERT_LE(std::fabs(u.thrust_mps2 - prev.thrust_mps2), L.thrust_rate_mps3 * h + 1e-12);
    ASSERT_LE(std::fabs(u.roll_rad - prev.roll_rad), L.tilt_rate_rad_s * h + 1e-12);
    ASSERT_LE(std::fabs(u.pitch_rad - prev.pitch_rad), L.tilt_rate_rad_s * h + 1e-12);
    if (i > 100) {  // after spin-up from idle
      ASSERT_GE(u.thrust_mps2, L.thrust_min_mps2);
    }
    prev = u;
  }
  EXPECT_EQ(limiter.apply({15.0, 0.5, 0.5, 0.0}, 0.0).thrust_mps2, prev.thrust_mps2) << "dt = 0: no change";
}

TEST(CommandRelayLimiter, RelayOutputIsLimitedForAggressiveValidPlans) {
  Params p = test::test_params();
  Relay relay(p, test::kHost);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> thrust(p.vehicle.thrust_min_mps2, p.vehicle.thrust_max_mps2),
      tilt(-p.vehicle.max_tilt_rad, p.vehicle.max_tilt_rad);
  std::vector<std::pair<TimeNs, AttitudeThrustCommand>> log;
  for (int t_ms = 0; t_ms < 3000; t_ms += 10) {
    const TimeNs now = t_ms * kMs;
    MpcCommand c = test::nominal_command("mpc-a", static_cast<std::uint64_t>(t_ms + 1), now - 25 * kMs);
    for (auto& u : c.plan) u = {thrust(rng), tilt(rng), tilt(rng), 0.0};  // bang-bang within limits
    relay.on_command(c, now);
    log.emplace_back(now, relay.tick(now));
  }
  EXPECT_EQ(relay.state(), RelayState::kNominal);
  expect_within_limits(p, log);
}

TEST(CommandRelayFailsafe, FallbackHoldsPositionOnAPointMass) {
  Params p = test::test_params();
  p.failsafe.fallback_timeout_s = 30.0;
  Flight f(p, {0.4, -0.3, 1.7}, {0.5, 0.2, -0.1});
  f.relay.on_reference_point({0.0, 0.0, 2.0}, 0.5);
  f.fly(8000, 300);
  EXPECT_EQ(f.relay.state(), RelayState::kFallback);
  EXPECT_LT((f.plant.p_W - Eigen::Vector3d(0, 0, 2)).norm(), 0.02) << f.plant.p_W.transpose();
  EXPECT_LT(f.plant.v_W.norm(), 0.02);
  EXPECT_NEAR(wrap_pi(f.plant.yaw_rad - 0.5), 0.0, 0.02);
  EXPECT_NEAR(f.log.back().second.thrust_n, p.vehicle.mass_kg * kGravity_mps2, 0.05);
  expect_within_limits(p, f.log);
}

TEST(CommandRelayFailsafe, FarReferenceIsNotChasedHoldsTheVehiclePosition) {
  Params p = test::test_params();
  p.failsafe.fallback_timeout_s = 30.0;
  Flight f(p, {3.0, 0.0, 2.0}, {0.0, 0.0, 0.0});
  f.relay.on_reference_point({-3.0, 0.0, 2.0}, 0.0);  // 6 m away > fallback.max_hold_offset_m = 2
  f.fly(5000, 300);
  EXPECT_EQ(f.relay.state(), RelayState::kFallback);
  EXPECT_GT(f.relay.hold_target_W().x(), 2.5);
  EXPECT_LT((f.plant.p_W - f.relay.hold_target_W()).norm(), 0.05);
}

TEST(CommandRelayFailsafe, LandDescendsAtTheRateAndDisarms) {
  Params p = test::test_params();
  Flight f(p, {0.0, 0.0, 2.5}, {0.0, 0.0, 0.0});
  f.relay.on_reference_point({0.0, 0.0, 2.5}, 0.0);
  f.fly(12000, 300);
  // Descent speed while clearly airborne and past the PD transient (e ~ t e^{-2t} for kp = kd = 4).
  std::vector<double> vz;
  std::size_t land_tick = 0, disarm_tick = 0;
  for (std::size_t i = 0; i < f.states.size(); ++i) {
    if (!land_tick && f.states[i] == RelayState::kLand) land_tick = i;
    if (!disarm_tick && f.states[i] == RelayState::kDisarmed) disarm_tick = i;
    if (f.states[i] == RelayState::kLand && f.p_log[i].z() < 1.4 && f.p_log[i].z() > 0.5) vz.push_back(f.v_log[i].z());
  }
  ASSERT_GT(land_tick, 0u);
  ASSERT_GT(disarm_tick, land_tick) << "never disarmed";
  // Last command 290 ms; not fresh at 350 (COAST), > 0.3 s later FALLBACK at 660, > 0.5 s later LAND.
  EXPECT_EQ(land_tick * 10, 1170u);
  ASSERT_FALSE(vz.empty());
  for (double v : vz) EXPECT_NEAR(v, -p.land.rate_mps, 0.03);
  // 2.5 m at 0.5 m/s: about 5 s, plus the touchdown.
  const double descent_s = static_cast<double>(disarm_tick - land_tick) * 0.01;
  EXPECT_GT(descent_s, 4.5);
  EXPECT_LT(descent_s, 6.5);
  EXPECT_EQ(f.relay.state(), RelayState::kDisarmed);
  EXPECT_EQ(f.log.back().second.thrust_n, 0.0);
  EXPECT_LT(f.plant.p_W.z(), p.land.landed_height_m);
  expect_within_limits(p, f.log);
}

TEST(CommandRelayFailsafe, BadOdometryIsCountedAndIgnored) {
  Params p = test::test_params();
  Relay relay(p, test::kHost);
  const TimeNs now = 1000 * kMs;
  EXPECT_TRUE(relay.on_odometry(test::odom_at(now, {0, 0, 2}), now));
  OdometrySample nan = test::odom_at(now + kMs, {std::numeric_limits<double>::quiet_NaN(), 0, 2});
  EXPECT_FALSE(relay.on_odometry(nan, now + kMs));
  EXPECT_FALSE(relay.on_odometry(test::odom_at(now - 500 * kMs, {0, 0, 2}), now + kMs)) << "stale (0.5 s > 0.1 s)";
  EXPECT_FALSE(relay.on_odometry(test::odom_at(now, {0, 0, 2}), now + 2 * kMs)) << "not newer";
  OdometrySample q = test::odom_at(now + 3 * kMs, {0, 0, 2});
  q.q_W_B.coeffs() << 0, 0, 0, 0;
  EXPECT_FALSE(relay.on_odometry(q, now + 3 * kMs)) << "zero quaternion";
  EXPECT_EQ(relay.counters().odom_rejected, 4u);
}

TEST(CommandRelayFailsafe, FallbackWithoutOdometryIsLevelAtHoverThrust) {
  Params p = test::test_params();
  Relay relay(p, test::kHost);
  for (int t_ms = 0; t_ms < 2000; t_ms += 10) {
    const TimeNs now = t_ms * kMs;
    if (t_ms < 200) relay.on_command(hover_command(static_cast<std::uint64_t>(t_ms + 1), now - 20 * kMs), now);
    relay.tick(now);  // no odometry at all
  }
  EXPECT_EQ(relay.state(), RelayState::kLand);
  const AttitudeThrustCommand u = relay.tick(2000 * kMs);
  EXPECT_NEAR(u.thrust_n, p.vehicle.mass_kg * kGravity_mps2 * p.land.open_loop_thrust_ratio, 1e-9);
  EXPECT_EQ(u.roll_rad, 0.0);
  EXPECT_EQ(u.pitch_rad, 0.0);
}

TEST(CommandRelayFailsafe, EarlyPlansNeedTheEarlyTolerance) {
  Params p = test::test_params();
  MpcCommand c = test::nominal_command("mpc-a", 1, 100 * kMs);
  c.plan_start_ns = 140 * kMs;  // delay compensation 40 ms, arrived after 30 ms
  const CommandResult early = Relay(p, test::kHost).on_command(c, 130 * kMs);
  EXPECT_EQ(early.verdict.reason, RejectReason::kCoverage);
  EXPECT_TRUE(early.verdict.early);
  ASSERT_TRUE(early.timed) << "an early plan still reports its round trip to the MPC";
  EXPECT_NEAR(early.timing.rtt_ms, 30.0, 1e-9);
  MpcCommand expired = test::nominal_command("mpc-a", 1, 100 * kMs);
  expired.plan_start_ns = 130 * kMs - 1500 * kMs;  // a plan that ended before now: not "early"
  const CommandResult late = Relay(p, test::kHost).on_command(expired, 130 * kMs);
  EXPECT_EQ(late.verdict.reason, RejectReason::kCoverage);
  EXPECT_FALSE(late.verdict.early);
  EXPECT_FALSE(late.timed);
  p.validation.early_tolerance_s = 0.02;
  Relay relay(p, test::kHost);
  EXPECT_TRUE(relay.on_command(c, 130 * kMs).verdict.accepted());
  relay.tick(130 * kMs);
  EXPECT_EQ(relay.state(), RelayState::kNominal);
  EXPECT_EQ(relay.tick(135 * kMs).roll_rad, 0.0) << "step 0 held until the plan starts";
}

}  // namespace
}  // namespace edgefly::relay
