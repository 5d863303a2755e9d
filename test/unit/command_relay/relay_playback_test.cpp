// Plan playback (Params::playback): timed plays step floor((now - plan_start) / dt) on the robot
// clock, so a plan that arrives RTT after its start skips RTT/dt steps (open-loop compensation);
// on_arrival plays step 0 when the plan arrives and step k k dt later (no compensation at all, the
// honest ablation). The test commands carry roll = 1e-3 k in step k, so the output names the step.
#include "relay_test_support.hpp"

#include "edgefly/common/params.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <map>

namespace edgefly::relay {
namespace {

using test::kMs;

// A 100 Hz MPC whose command j is solved from odometry stamped 5 + 10 j ms (its plan starts there)
// and arrives delay_ms later; the relay ticks every 10 ms. Returns, per tick in NOMINAL or COAST,
// the played step (roll / 1e-3) and the command played (yaw rate / 1e-3).
struct Played {
  std::map<int, int> step_at_ms;
  std::map<int, int> command_at_ms;
  std::map<int, RelayState> state_at_ms;
};

Played fly(const std::string& playback, int delay_ms, int end_ms, int lose_from_ms = -1, int lose_to_ms = -1) {
  Params p = test::test_params();
  p.playback = playback;
  p.validation.max_age_s = 0.5;
  // No slew limits: the output is the played step itself.
  p.vehicle.tilt_rate_rad_s = 1e6;
  p.vehicle.thrust_rate_mps3 = 1e6;
  Relay relay(p, test::kHost);
  std::multimap<int, MpcCommand> arrivals;  // by arrival ms
  for (int j = 0; 5 + 10 * j < end_ms; ++j) {
    const int gen_ms = 5 + 10 * j;
    if (gen_ms >= lose_from_ms && gen_ms < lose_to_ms) continue;
    arrivals.emplace(gen_ms + delay_ms, test::nominal_command("mpc-a", static_cast<std::uint64_t>(j), gen_ms * kMs));
  }
  Played out;
  auto next = arrivals.begin();
  for (int t = 0; t < end_ms; ++t) {
    for (; next != arrivals.end() && next->first == t; ++next) relay.on_command(next->second, t * kMs);
    if (t % 10 != 0) continue;
    const AttitudeThrustCommand c = relay.tick(t * kMs);
    out.state_at_ms[t] = relay.state();
    if (relay.state() == RelayState::kNominal || relay.state() == RelayState::kCoast) {
      out.step_at_ms[t] = static_cast<int>(std::lround(c.roll_rad / 1e-3));
      out.command_at_ms[t] = static_cast<int>(std::lround(c.yaw_rate_rad_s / 1e-3));
    }
  }
  return out;
}

TEST(RelayPlayback, TimedSkipsTheStepsThePlanSpentInTransit) {
  const Played r = fly("timed", 80, 1000);
  ASSERT_GT(r.step_at_ms.size(), 80u);
  for (const auto& [t, step] : r.step_at_ms) {
    // Newest arrival at or before t: the command generated at g = 5 + 10 j with g + 80 <= t.
    const int g = 5 + 10 * ((t - 80 - 5) / 10);
    EXPECT_EQ(step, (t - g) / 10) << "tick " << t << " ms";
    EXPECT_GE(step, 8) << "an 80 ms old plan starts 8 steps in";
  }
}

TEST(RelayPlayback, OnArrivalPlaysStepZeroWhenThePlanArrives) {
  const Played r = fly("on_arrival", 80, 1000);
  ASSERT_GT(r.step_at_ms.size(), 80u);
  for (const auto& [t, step] : r.step_at_ms) {
    const int arrival = 5 + 10 * ((t - 80 - 5) / 10) + 80;  // newest arrival at or before t
    EXPECT_EQ(step, (t - arrival) / 10) << "tick " << t << " ms";
    EXPECT_EQ(step, 0) << "a fresh command every 10 ms: always its first step";
  }
  // The same newest command as timed plays: only the step differs.
  const Played timed = fly("timed", 80, 1000);
  EXPECT_EQ(r.command_at_ms, timed.command_at_ms);
  EXPECT_EQ(r.state_at_ms, timed.state_at_ms);
}

TEST(RelayPlayback, OnArrivalAdvancesFromTheArrivalWhileCommandsAreLost) {
  // Commands generated at 305 .. 335 are lost: seq 29 (generated at 295, arrived at 375) plays on,
  // one step per 10 ms from its arrival, until seq 34 (generated at 345) arrives at 425.
  const Played r = fly("on_arrival", 80, 800, 300, 340);
  for (int t = 380; t <= 420; t += 10) {
    ASSERT_TRUE(r.step_at_ms.count(t)) << t;
    EXPECT_EQ(r.command_at_ms.at(t), 29) << t;
    EXPECT_EQ(r.step_at_ms.at(t), (t - 375) / 10) << t;  // 0, 1, 2, 3, 4
  }
  EXPECT_EQ(r.command_at_ms.at(430), 34);
  EXPECT_EQ(r.step_at_ms.at(430), 0);
  // Positive control: timed plays the same command further along its own timeline.
  const Played timed = fly("timed", 80, 800, 300, 340);
  for (int t = 380; t <= 420; t += 10) {
    EXPECT_EQ(timed.command_at_ms.at(t), 29) << t;
    EXPECT_EQ(timed.step_at_ms.at(t), (t - 295) / 10) << t;  // 8 .. 12
  }
}

TEST(RelayPlayback, WithoutDelayBothModesPlayTheSameStep) {
  // A plan that arrives at its own start: nothing to skip, the modes agree.
  const Played a = fly("on_arrival", 0, 500), t = fly("timed", 0, 500);
  EXPECT_EQ(a.step_at_ms, t.step_at_ms);
  EXPECT_FALSE(a.step_at_ms.empty());
}

TEST(RelayPlayback, AnUnknownModeIsRefusedNamingTheKey) {
  Params p;
  p.playback = "sometimes";
  const auto errors = validate(p);
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_NE(errors[0].find("playback=sometimes"), std::string::npos) << errors[0];
  EXPECT_THROW(Relay(p, test::kHost), std::invalid_argument);
  Params q;
  params::Table table;
  bind(table, q);
  EXPECT_TRUE(table.set("playback=on_arrival").empty());
  EXPECT_TRUE(table.validate().empty());
  EXPECT_EQ(q.playback, "on_arrival");
  EXPECT_TRUE(table.set("playback=late").empty());
  const auto choice = table.validate();
  ASSERT_FALSE(choice.empty());
  EXPECT_NE(choice[0].find("playback"), std::string::npos) << choice[0];
}

}  // namespace
}  // namespace edgefly::relay
