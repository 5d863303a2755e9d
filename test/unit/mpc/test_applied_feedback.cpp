// The relay tells the edge what the vehicle flew (RelayStatus.applied*, recover_needed), and the MPC
// predicts with it (issue 16; docs/relay.md, "Applied-input feedback"). A closed loop of the two
// per-cycle paths the executables run, relay::RelayCycle and mpc::MpcCycle, at the message boundary
// (every message converted as on the wire, no DDS), over a simulated link of 20 ms each way, flying
// the circle with the MPC's own model as the plant. The command downlink fails for 0.8 s: the relay
// coasts on its buffered plan, falls back to its position hold, and returns to NOMINAL when the
// commands come back.
//
// Asserted, with the bounds in the test: the feedback reached the MPC (messages taken, solves that
// used it); the first plan the relay plays after FALLBACK starts from a predicted state close to the
// plant's true state at its start; and the roll/pitch the relay plays steps at the switch by no more
// than its tilt-rate limit allows in one period. The controls: the same flight with
// delay.applied_feedback off fails the start-state bounds (the MPC assumes the plans it sent during
// the outage were flown), and the flight with the relay's limit lifted shows the plan's own demand
// at the switch exceeds the step bound (so that bound is the relay's, and the check can fail).
#include "mpc_test_support.hpp"

#include <edgefly/command_relay/relay_cycle.hpp>
#include <edgefly/common/clock.hpp>
#include <edgefly/common/convert.hpp>
#include <edgefly/common/stats.hpp>
#include <edgefly/mpc/mpc_cycle.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <deque>
#include <map>
#include <vector>

namespace edgefly::mpc {
namespace {

constexpr TimeNs kMs = 1'000'000;

struct Flight {
  bool recovered = false;                 // FALLBACK, then NOMINAL again
  std::vector<RelayState> states;         // visited, in order
  double x0_position_error_m = NAN;       // first plan played after FALLBACK: |predicted - true| at its start
  double x0_velocity_error_mps = NAN;
  double x0_attitude_error_rad = NAN;     // roll and pitch, the larger
  double switch_step_rad = NAN;           // |played roll/pitch at the first NOMINAL tick - the tick before|
  double nominal_step_p99_rad = NAN;      // tick-to-tick change in NOMINAL before the outage (the scale)
  std::uint64_t feedback_taken = 0;       // relay status messages the MPC took as feedback
  std::uint64_t steps_with_feedback = 0;  // solves that predicted with it
};

/// tilt_rate_rad_s: the relay's roll/pitch rate limit (NaN: the shipped default).
Flight fly(bool feedback, double tilt_rate_rad_s = NAN) {
  Params p;  // the MPC's defaults: N = 100, dt = 10 ms, delay compensation on
  p.applied_feedback = feedback;
  relay::Params rp;
  if (std::isfinite(tilt_rate_rad_s)) rp.vehicle.tilt_rate_rad_s = tilt_rate_rad_s;
  relay::RelayCycle relay(rp, /*own_host_id=*/1);
  metrics::Registry registry;
  MpcCycle mpc(p, GateParams{}, CycleOptions{"mpc-a", /*edge_host_id=*/2, /*diagnostics_every=*/0}, registry, "");

  const TimeNs dt = s_to_ns(p.dt_s), up = 20 * kMs, down = 20 * kMs;
  const TimeNs t0 = 1000'000 * kMs;  // both clocks (the relay judges on the robot clock alone)
  const TimeNs outage_from = t0 + 4000 * kMs, outage_to = t0 + 4800 * kMs;  // commands lost, sent in here
  const TimeNs end = t0 + 7000 * kMs;
  const double t0_s = ns_to_s(t0);
  const auto circle = [t0_s](double t_s) { return test::circle(t_s - t0_s); };

  test::Plant plant(p);
  plant.x = test::hover_state({2.0, 0.0, 2.0});
  plant.t_ns = t0;
  trajectory_msgs::msg::MultiDOFJointTrajectory ref_msg;
  convert::to_msg(test::preview(circle, t0, p.dt_s, 10.0), "world", ref_msg);
  mpc.commit_reference(mpc.convert_reference(ref_msg));

  // In flight: uplink (odometry, relay status, loop timing) and downlink (commands), by arrival.
  struct Up {
    TimeNs at;
    int kind;  // 0 odometry, 1 status, 2 timing
    nav_msgs::msg::Odometry odom;
    edgefly::msg::RelayStatus status;
    edgefly::msg::LoopTiming timing;
  };
  std::deque<Up> uplink;
  std::deque<std::pair<TimeNs, edgefly::msg::MpcCommand>> downlink;
  std::map<TimeNs, StateVec> truth;          // plant state at each tick
  std::map<std::uint64_t, std::pair<TimeNs, StateVec>> predicted;  // seq -> plan start, predicted x0

  Flight f;
  RelayState last = RelayState::kWait;
  bool fell_back = false;
  double prev_roll = 0.0, prev_pitch = 0.0;
  std::vector<double> steps;
  int tick = 0;
  for (TimeNs t = t0; t < end; t += dt, ++tick) {
    truth[t] = plant.x;
    // 1. the relay: commands that arrived by now, odometry and reference point (local), its tick
    while (!downlink.empty() && downlink.front().first <= t) {
      const relay::CommandResult& r = relay.on_command(downlink.front().second, downlink.front().first);
      if (r.timed) {
        Up u{downlink.front().first + up, 2, {}, {}, relay.timing_msg()};
        uplink.push_back(u);
      }
      downlink.pop_front();
    }
    const OdometrySample odom = plant.odometry();
    relay.relay().on_odometry(odom, t);
    relay.relay().on_reference_point(circle(ns_to_s(t)).p_W, 0.0);
    const AttitudeThrustCommand& out = relay.tick(t);
    const RelayState state = relay.relay().state();
    if (state != last) {
      f.states.push_back(state);
      if (state == RelayState::kFallback) fell_back = true;
      if (state == RelayState::kNominal && fell_back && !f.recovered) {
        f.recovered = true;
        f.switch_step_rad = std::max(std::fabs(out.roll_rad - prev_roll), std::fabs(out.pitch_rad - prev_pitch));
        // The plan it plays from now: its predicted start state against the plant's true one.
        const std::uint64_t seq = relay.status(t).applied_seq();
        const auto it = predicted.find(seq);
        if (it != predicted.end() && truth.count(it->second.first)) {
          const StateVec& xp = it->second.second;
          const StateVec& xt = truth.at(it->second.first);
          f.x0_position_error_m = (xp.segment<3>(kPx) - xt.segment<3>(kPx)).norm();
          f.x0_velocity_error_mps = (xp.segment<3>(kVx) - xt.segment<3>(kVx)).norm();
          f.x0_attitude_error_rad = std::max(std::fabs(xp[kRoll] - xt[kRoll]), std::fabs(xp[kPitch] - xt[kPitch]));
        }
      }
      last = state;
    }
    if (state == RelayState::kNominal && t > t0 + 2000 * kMs && t < outage_from)
      steps.push_back(std::max(std::fabs(out.roll_rad - prev_roll), std::fabs(out.pitch_rad - prev_pitch)));
    prev_roll = out.roll_rad;
    prev_pitch = out.pitch_rad;
    if (tick % 5 == 0) {  // the status at 20 Hz, as status_rate_hz ships
      Up u{t + up, 1, {}, relay.status(t), {}};
      uplink.push_back(u);
    }
    Up u{t + up, 0, {}, {}, {}};
    convert::to_msg(odom, "world", "uav1/base_link", u.odom);
    uplink.push_back(u);

    // 2. the edge: what arrived by now, in order; a solve for each odometry sample taken
    while (!uplink.empty() && uplink.front().at <= t) {
      const Up& m = uplink.front();
      if (m.kind == 1) {
        mpc.on_relay_status(m.status);
      } else if (m.kind == 2) {
        mpc.on_loop_timing(m.timing);
      } else if (!mpc.on_odometry(m.odom, m.at) && mpc.take()) {
        const SolveOutcome& o = mpc.solve();
        const std::uint64_t seq = mpc.command_msg().seq();
        predicted[seq] = {o.result->plan_start_ns, mpc.controller().problem().x0};
        if (m.at < outage_from || m.at >= outage_to) downlink.emplace_back(m.at + down, mpc.command_msg());
      }
      uplink.pop_front();
    }

    // 3. the vehicle flies the relay's output for one period
    PlanStep u_applied{out.thrust_n / rp.vehicle.mass_kg, out.roll_rad, out.pitch_rad, out.yaw_rate_rad_s};
    plant.apply(u_applied, p.dt_s);
  }
  f.nominal_step_p99_rad = stats::percentile(steps, 0.99);  // NaN over no sample
  f.feedback_taken = mpc.feedback_taken();
  f.steps_with_feedback = mpc.controller().steps_with_feedback();
  return f;
}

void print(const char* name, const Flight& f) {
  std::printf("%s: recovered %d, x0 error %.4f m, %.4f m/s, %.4f rad; attitude step at the switch %.4f rad "
              "(NOMINAL p99 %.4f); feedback taken %llu, solves with it %llu\n",
              name, f.recovered, f.x0_position_error_m, f.x0_velocity_error_mps, f.x0_attitude_error_rad,
              f.switch_step_rad, f.nominal_step_p99_rad, static_cast<unsigned long long>(f.feedback_taken),
              static_cast<unsigned long long>(f.steps_with_feedback));
}

TEST(AppliedFeedback, AfterFallbackTheFirstPlanStartsFromTheFlownStateAndTheRelayBoundsTheStep) {
  const Flight with = fly(true);
  const Flight without = fly(false);
  const Flight unlimited = fly(true, 50.0);
  print("feedback on ", with);
  print("feedback off", without);
  print("feedback on, relay tilt rate 50 rad/s", unlimited);

  // Both flights had the episode: NOMINAL, COAST, FALLBACK, and NOMINAL again.
  for (const Flight* f : {&with, &without}) {
    ASSERT_TRUE(f->recovered);
    ASSERT_GE(f->states.size(), 4u);
    EXPECT_EQ(f->states[0], RelayState::kNominal);
    EXPECT_EQ(f->states[1], RelayState::kCoast);
    EXPECT_EQ(f->states[2], RelayState::kFallback);
    EXPECT_EQ(f->states[3], RelayState::kNominal);
    ASSERT_TRUE(std::isfinite(f->x0_position_error_m)) << "the played plan's prediction was not found";
  }
  // The feedback reached the MPC: 20 Hz for 7 s, and (nearly) every solve predicted with it.
  EXPECT_GE(with.feedback_taken, 130u);
  EXPECT_GE(with.steps_with_feedback, 600u);
  EXPECT_EQ(without.steps_with_feedback, 0u);

  // The start state of the first plan played after FALLBACK (with feedback; measured 0.0000 m,
  // 0.0002 m/s, 0.0018 rad), and the control: without the feedback the MPC assumes the plans it sent
  // during the outage were flown, and the same bounds fail (measured 0.026 m/s, 0.16 rad).
  EXPECT_LE(with.x0_position_error_m, 0.001);
  EXPECT_LE(with.x0_velocity_error_mps, 0.002);
  EXPECT_LE(with.x0_attitude_error_rad, 0.01);
  EXPECT_GT(without.x0_velocity_error_mps, 0.002);
  EXPECT_GT(without.x0_attitude_error_rad, 0.01);
  EXPECT_GT(without.x0_attitude_error_rad, 10.0 * with.x0_attitude_error_rad);

  // The played attitude at the switch steps by at most the relay's tilt-rate limit in one period
  // (3 rad/s x 10 ms shipped). The control: the plan itself asks for much more at once (the MPC
  // catches up the lag the position hold left; measured 0.42 rad with the limit lifted), so the
  // bound is the relay's doing and the check can fail.
  const double bound = relay::Params{}.vehicle.tilt_rate_rad_s * 0.01 + 1e-9;
  EXPECT_LE(with.switch_step_rad, bound);
  EXPECT_LE(without.switch_step_rad, bound);
  EXPECT_GT(unlimited.switch_step_rad, 3.0 * bound);
  // Lifting the limit changes nothing upstream: the same prediction.
  EXPECT_NEAR(unlimited.x0_attitude_error_rad, with.x0_attitude_error_rad, 0.005);
}

}  // namespace
}  // namespace edgefly::mpc
