// The MPC input gate (edgefly/mpc/input_gate.hpp), the one gate of edgefly-mpc and of every vehicle
// of edgefly-mpc-fleet: each odometry check refuses its case and counts it by reason (each with the
// genuine sample accepted beside it), the rate limit keeps a jittered stream at rate_hz whole and
// thins a faster one to rate_hz, and the RTT filter feeds the delay only once it has its minimum.
#include <edgefly/mpc/input_gate.hpp>
#include <edgefly/mpc/rtt_filter.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

namespace edgefly::mpc {
namespace {

constexpr TimeNs kMs = 1'000'000;
constexpr TimeNs kT0 = 1'700'000'000'000'000'000LL;  // a wall-clock time

OdometrySample sample(TimeNs stamp_ns) {
  OdometrySample s;
  s.stamp_ns = stamp_ns;
  s.p_W = {1.0, 2.0, 1.5};
  s.v_W = {0.5, 0.0, 0.0};
  return s;
}

GateParams synchronized() {
  GateParams p;
  p.clocks = "synchronized";
  return p;
}

TEST(MpcInputGate, RefusesEachRogueKindByReasonAndAcceptsTheGenuineStream) {
  InputGate gate{synchronized()};
  TimeNs t = kT0;
  // Genuine samples, 10 ms apart, received 1 ms after their stamp: all accepted.
  for (int i = 0; i < 10; ++i, t += 10 * kMs) EXPECT_FALSE(gate.check_odometry(true, sample(t), t + kMs)) << i;
  const TimeNs last = t - 10 * kMs;

  EXPECT_EQ(gate.check_odometry(false, sample(t), t + kMs), OdomReject::kNonFinite);
  OdometrySample far = sample(t);
  far.p_W.z() = 2e4;  // beyond odom_max_position_m 1e4
  EXPECT_EQ(gate.check_odometry(true, far, t + kMs), OdomReject::kRange);
  OdometrySample fast = sample(t);
  fast.v_W = {0.0, -150.0, 0.0};  // beyond odom_max_speed_mps 100
  EXPECT_EQ(gate.check_odometry(true, fast, t + kMs), OdomReject::kRange);
  // 0.6 s ahead of the edge clock (max_odom_future_s 0.5); accepted, it would make all that follows "out of order".
  EXPECT_EQ(gate.check_odometry(true, sample(t + 600 * kMs), t), OdomReject::kFuture);
  EXPECT_EQ(gate.check_odometry(true, sample(last), t + kMs), OdomReject::kOrder);             // duplicate
  EXPECT_EQ(gate.check_odometry(true, sample(last - 30 * kMs), t + kMs), OdomReject::kOrder);  // reordered
  EXPECT_EQ(gate.check_odometry(true, sample(t), t + 600 * kMs), OdomReject::kStale);  // 0.6 s > max_odom_age_s 0.5

  const OdomRejections& r = gate.rejected();
  EXPECT_EQ(r.nonfinite, 1u);
  EXPECT_EQ(r.range, 2u);
  EXPECT_EQ(r.future, 1u);
  EXPECT_EQ(r.order, 2u);
  EXPECT_EQ(r.stale, 1u);
  EXPECT_EQ(r.total(), 7u);
  EXPECT_EQ(gate.rejected(OdomReject::kRange), 2u);
  // The future sample was not taken as the newest: the next genuine one is accepted (positive control).
  EXPECT_FALSE(gate.check_odometry(true, sample(t), t + kMs));
  // Within the limits on both clocks: 0.4 s ahead and 0.4 s old are accepted.
  EXPECT_FALSE(gate.check_odometry(true, sample(t + 400 * kMs), t));
  EXPECT_FALSE(gate.check_odometry(true, sample(t + 410 * kMs), t + 810 * kMs));
  EXPECT_EQ(r.total(), 7u);
}

TEST(MpcInputGate, DescribesARefusalWithItsValueAndKey) {
  InputGate gate{synchronized()};
  OdometrySample far = sample(kT0);
  far.p_W.x() = -3e4;
  ASSERT_EQ(gate.check_odometry(true, far, kT0), OdomReject::kRange);
  EXPECT_NE(gate.describe(OdomReject::kRange, far, kT0).find("odom_max_position_m"), std::string::npos);
  EXPECT_NE(gate.describe(OdomReject::kFuture, sample(kT0 + 700 * kMs), kT0).find("0.700 s ahead"), std::string::npos);
  EXPECT_NE(gate.describe(OdomReject::kStale, sample(kT0), kT0 + 900 * kMs).find("max_odom_age_s"), std::string::npos);
  EXPECT_STREQ(to_string(OdomReject::kFuture), "future");
}

TEST(MpcInputGate, CrossClockChecksCanBeSwitchedOff) {
  GateParams p = synchronized();
  p.max_odom_age_s = 0.0;
  p.max_odom_future_s = 0.0;
  p.max_odom_jump_s = 0.0;  // the receive times below run backwards: the jump check would see 2 h
  InputGate gate(p);
  // An hour apart on the two clocks: neither stale nor future; order still judged on the stamps.
  EXPECT_FALSE(gate.check_odometry(true, sample(kT0), kT0 + 3600'000 * kMs));
  EXPECT_FALSE(gate.check_odometry(true, sample(kT0 + 10 * kMs), kT0 - 3600'000 * kMs));
  EXPECT_EQ(gate.check_odometry(true, sample(kT0 + 10 * kMs), kT0), OdomReject::kOrder);
  EXPECT_EQ(gate.rejected().total(), 1u);
}

// Issue 16: two hosts, two clocks. With the default independent clocks a robot clock that is 5 s
// ahead, an hour behind or drifting never makes a genuine sample stale or future; the order check
// still judges the stamps. The same samples with synchronized declared are refused (the control).
TEST(MpcInputGateClocks, IndependentClocksJudgeNoAgeAcrossThem) {
  ASSERT_EQ(GateParams{}.clocks, "independent");
  for (const TimeNs offset : {5'000 * kMs, -3'600'000 * kMs, 600 * kMs}) {
    InputGate independent{GateParams{}};
    InputGate declared{synchronized()};
    EXPECT_FALSE(independent.clocks_synchronized());
    EXPECT_TRUE(declared.clocks_synchronized());
    for (int i = 0; i < 50; ++i) {
      const TimeNs robot = kT0 + offset + i * 10 * kMs, edge = kT0 + i * 10 * kMs + kMs;
      EXPECT_FALSE(independent.check_odometry(true, sample(robot), edge)) << offset << " " << i;
      EXPECT_TRUE(declared.check_odometry(true, sample(robot), edge).has_value()) << offset << " " << i;
    }
    EXPECT_EQ(independent.rejected().total(), 0u);
    EXPECT_EQ(declared.rejected().total(), 50u);
    EXPECT_EQ(declared.rejected(offset > 0 ? OdomReject::kFuture : OdomReject::kStale), 50u);
    // Order is still judged on the robot's stamps alone.
    EXPECT_EQ(independent.check_odometry(true, sample(kT0 + offset), kT0 + kMs), OdomReject::kOrder);
  }
}

// With independent clocks the cross-clock future check is off, so the gate judges the lag (edge receive
// minus robot stamp) against the smallest lag it accepted: a sample whose lag is max_odom_jump_s below it
// is refused as future, whatever the clock offset. Before this check one such sample was accepted and every genuine sample
// after it refused as out of order.
TEST(MpcInputGateClocks, IndependentClocksRefuseAStampJumpAndKeepTheGenuineStream) {
  for (const TimeNs offset : {5'000 * kMs, -3'600'000 * kMs}) {
    InputGate gate{GateParams{}};
    TimeNs robot = kT0 + offset, edge = kT0 + 3 * kMs;
    for (int i = 0; i < 20; ++i, robot += 10 * kMs, edge += 10 * kMs)
      EXPECT_FALSE(gate.check_odometry(true, sample(robot), edge)) << i;
    // A rogue sample 10 s ahead of the robot's timeline.
    const TimeNs rogue = robot + 10'000 * kMs;
    EXPECT_EQ(gate.check_odometry(true, sample(rogue), edge), OdomReject::kFuture);
    EXPECT_NE(gate.describe(OdomReject::kFuture, sample(rogue), edge).find("max_odom_jump_s"), std::string::npos);
    // Positive control: the genuine stream goes on being accepted, the rogue interleaved with it refused each time.
    for (int i = 0; i < 200; ++i, robot += 10 * kMs, edge += 10 * kMs) {
      EXPECT_FALSE(gate.check_odometry(true, sample(robot), edge)) << i;
      EXPECT_EQ(gate.check_odometry(true, sample(rogue + i * 10 * kMs), edge + kMs), OdomReject::kFuture) << i;
    }
    EXPECT_EQ(gate.rejected(OdomReject::kFuture), 201u);
    EXPECT_EQ(gate.rejected().order, 0u);
    EXPECT_EQ(gate.reanchors(), 0u);  // an interleaved rogue stream is never taken up
    // A drained backlog is no jump: a sample 2 s late (a hung MPC's socket buffer after SIGCONT), then
    // fresh ones again. Judged against the last sample's lag the fresh one would look 2 s ahead; judged
    // against the smallest lag it is not.
    EXPECT_FALSE(gate.check_odometry(true, sample(robot), edge + 2'000 * kMs));
    EXPECT_FALSE(gate.check_odometry(true, sample(robot + 10 * kMs), edge + 2'001 * kMs));
    robot += 2'010 * kMs, edge += 2'010 * kMs;
    for (int i = 0; i < 20; ++i, robot += 10 * kMs, edge += 10 * kMs)
      EXPECT_FALSE(gate.check_odometry(true, sample(robot), edge)) << i;
    EXPECT_EQ(gate.rejected().total(), 201u);
    EXPECT_EQ(gate.reanchors(), 0u);
  }
  // The check can be switched off (the control that it is this key that refuses).
  GateParams off;
  off.max_odom_jump_s = 0.0;
  InputGate gate{off};
  EXPECT_FALSE(gate.check_odometry(true, sample(kT0), kT0));
  EXPECT_FALSE(gate.check_odometry(true, sample(kT0 + 10'000 * kMs), kT0 + 10 * kMs));
}

TEST(MpcInputGateClocks, ADriftingRobotClockIsNoJump) {
  // 200 ppm fast for 2 hours of 100 Hz samples: the lag falls by 1.44 s in all, 2 us per sample.
  InputGate gate{GateParams{}};
  TimeNs robot = kT0, edge = kT0 + 5 * kMs;
  for (int i = 0; i < 720'000; ++i, robot += 10'002'000, edge += 10 * kMs) ASSERT_FALSE(gate.check_odometry(true, sample(robot), edge)) << i;
  EXPECT_EQ(gate.rejected().total(), 0u);
}

TEST(MpcInputGateClocks, ARobotClockStepIsTakenUpAfterOneSecondOfTheNewTimeline) {
  InputGate gate{GateParams{}};
  TimeNs robot = kT0, edge = kT0 + 7 * kMs;
  for (int i = 0; i < 10; ++i, robot += 10 * kMs, edge += 10 * kMs) EXPECT_FALSE(gate.check_odometry(true, sample(robot), edge));
  robot += 5'000 * kMs;  // the robot's clock steps 5 s forward (an NTP step)
  int refused = 0;
  for (int i = 0; i < 150; ++i, robot += 10 * kMs, edge += 10 * kMs) {
    if (gate.check_odometry(true, sample(robot), edge)) {
      ++refused;
      EXPECT_LT(i, 101) << "still refused after kReanchorS";
    }
  }
  EXPECT_EQ(refused, 100);  // 1 s of 100 Hz samples, then taken up
  EXPECT_EQ(gate.reanchors(), 1u);
  EXPECT_EQ(gate.rejected(OdomReject::kFuture), 100u);
}

TEST(MpcInputGateClocks, NoCrossClockDelayBeforeTheRelaysRtts) {
  // Feedback before the RTT filter's minimum count: 0 with independent clocks (no "edge now minus
  // robot stamp", wrong by the offset), NaN (the odometry's age) only when synchronized.
  InputGate independent{GateParams{}};
  EXPECT_DOUBLE_EQ(independent.delay_s(), 0.0);
  InputGate declared{synchronized()};
  EXPECT_TRUE(std::isnan(declared.delay_s()));
  for (int i = 0; i < 5; ++i) independent.on_rtt_ms(2.0);
  EXPECT_DOUBLE_EQ(independent.delay_s(), 0.002);  // the relay's RTTs, on the robot clock alone
  // odom_age needs both clocks: refused with independent ones, with the fix in the message.
  GateParams p;
  p.delay_source = "odom_age";
  try {
    InputGate g{p};
    ADD_FAILURE() << "odom_age accepted with independent clocks";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("timing.clocks=synchronized"), std::string::npos) << e.what();
  }
  p.clocks = "synchronised";  // not a value
  EXPECT_THROW(InputGate{p}, std::invalid_argument);
}

/// Solves of a stream of n samples at rate_hz (stamps jittered uniformly by +-jitter_ms).
int solved(InputGate& gate, double stream_hz, int n, double jitter_ms, std::uint64_t seed = 7) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> jitter(-jitter_ms, jitter_ms);
  int solves = 0;
  for (int i = 0; i < n; ++i) {
    const TimeNs stamp = kT0 + static_cast<TimeNs>(std::llround((i / stream_hz + jitter(rng) * 1e-3) * 1e9));
    if (gate.solve_due(stamp)) ++solves;
  }
  return solves;
}

TEST(MpcInputGateRate, A100HzStreamWithStampJitterIsNotHalved) {
  // +-4.5 ms around the 10 ms grid: neighbours can be 1 ms apart, or 19 ms.
  for (const std::uint64_t seed : {1u, 2u, 3u, 4u, 5u}) {
    InputGate gate{GateParams{}};  // rate_hz 100
    EXPECT_EQ(solved(gate, 100.0, 2000, 4.5, seed), 2000) << "seed " << seed;
    EXPECT_EQ(gate.skipped_rate(), 0u);
  }
}

// The control of the test above: the rules the gate replaced do drop samples of such streams, so
// the jitter is hard enough to tell a rate limit that drops samples from one that does not.
struct FormerRules {
  TimeNs period = 10 * kMs;
  // edgefly-mpc's: skip a sample stamped less than 3/4 of a period after the last solved one.
  bool have_last = false;
  TimeNs last = 0;
  bool single(TimeNs stamp) {
    if (have_last && stamp - last < period * 3 / 4) return false;
    have_last = true;
    last = stamp;
    return true;
  }
  // edgefly-mpc-fleet's: skip one earlier than half a period before a due time that advances one
  // period per solve (anchored at the first sample).
  TimeNs next_due = 0;
  bool fleet(TimeNs stamp) {
    if (next_due != 0 && stamp < next_due - period / 2) return false;
    next_due = next_due == 0 ? stamp + period : std::max(next_due + period, stamp + period / 2);
    return true;
  }
};

TEST(MpcInputGateRate, TheFormerRulesDropSamplesTheGateKeeps) {
  // A 100 Hz stream whose first sample is 4 ms late and whose second is 2 ms early.
  const TimeNs stamps[] = {kT0 + 4 * kMs, kT0 + 10 * kMs - 2 * kMs, kT0 + 20 * kMs, kT0 + 30 * kMs};
  FormerRules former;
  InputGate gate{GateParams{}};
  int single = 0, fleet = 0, bucket = 0;
  for (const TimeNs t : stamps) {
    single += former.single(t) ? 1 : 0;
    fleet += former.fleet(t) ? 1 : 0;
    bucket += gate.solve_due(t) ? 1 : 0;
  }
  EXPECT_EQ(single, 3);  // the second sample dropped (4 ms after the first)
  EXPECT_EQ(fleet, 3);   // the second sample dropped (before the grid of the late first one)
  EXPECT_EQ(bucket, 4);
  // And on long jittered streams the former 3/4-period rule drops about a quarter.
  for (const std::uint64_t seed : {1u, 2u, 3u}) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> jitter(-4.5, 4.5);
    FormerRules f;
    int kept = 0;
    for (int i = 0; i < 2000; ++i)
      kept += f.single(kT0 + i * 10 * kMs + static_cast<TimeNs>(std::llround(jitter(rng) * 1e6))) ? 1 : 0;
    EXPECT_LT(kept, 1700) << "seed " << seed;
  }
}

TEST(MpcInputGateRate, A200HzStreamIsThinnedTo100) {
  InputGate gate{GateParams{}};
  const int n = solved(gate, 200.0, 2000, 0.5);  // 10 s of samples
  EXPECT_NEAR(n, 1000, 2);
  EXPECT_EQ(gate.skipped_rate(), static_cast<std::uint64_t>(2000 - n));
}

TEST(MpcInputGateRate, A150HzStreamIsThinnedTo100NotTo75) {
  InputGate gate{GateParams{}};
  EXPECT_NEAR(solved(gate, 150.0, 1500, 0.0), 1000, 2);  // 10 s
}

TEST(MpcInputGateRate, AGapDoesNotLetABurstThrough) {
  InputGate gate{GateParams{}};
  EXPECT_TRUE(gate.solve_due(kT0));
  // 1 s of silence, then a 1 kHz burst for 100 ms: still at most rate_hz.
  int n = 0;
  for (int i = 0; i < 100; ++i) n += gate.solve_due(kT0 + 1000 * kMs + i * kMs) ? 1 : 0;
  EXPECT_GE(n, 10);
  EXPECT_LE(n, 10 + InputGate::kRateBurst);  // the bucket's two, then one per period
}

TEST(MpcInputGateDelay, FollowsDelaySource) {
  GateParams p;
  p.delay_source = "fixed";
  p.fixed_delay_s = 0.02;
  EXPECT_DOUBLE_EQ(InputGate(p).delay_s(), 0.02);
  p.delay_source = "odom_age";
  p.clocks = "synchronized";
  EXPECT_TRUE(std::isnan(InputGate(p).delay_s()));
  p.delay_source = "feedback";
  InputGate gate(p);
  // The RTT filter's minimum count (5): a cold-start outlier alone never becomes the delay.
  gate.on_rtt_ms(250.0);
  for (int i = 0; i < 3; ++i) gate.on_rtt_ms(1.0);
  EXPECT_TRUE(std::isnan(gate.delay_s()));
  gate.on_rtt_ms(1.0);
  EXPECT_DOUBLE_EQ(gate.delay_s(), 0.001);
  gate.on_rtt_ms(NAN);  // ignored
  gate.on_rtt_ms(-1.0);
  EXPECT_EQ(gate.rtt_filter().count(), 5u);
  p.delay_source = "guess";
  EXPECT_THROW(InputGate{p}, std::invalid_argument);
}

// Moved with RttFilter from the fleet core's tests.
TEST(MpcRttFilter, WaitsForMinSamplesThenTakesTheMedian) {
  RttFilter f(5, 3);
  f.add(0.100);  // cold-start outlier
  f.add(0.002);
  EXPECT_TRUE(std::isnan(f.estimate()));
  f.add(0.001);
  EXPECT_DOUBLE_EQ(f.estimate(), 0.002);
  f.add(0.003);
  EXPECT_DOUBLE_EQ(f.estimate(), 0.0025);  // {0.1, 0.002, 0.001, 0.003}
  f.add(NAN);
  f.add(-1.0);
  EXPECT_EQ(f.count(), 4u);
}

TEST(MpcRttFilter, ForgetsAStallAfterHalfAWindow) {
  RttFilter f(5, 1);
  for (int i = 0; i < 5; ++i) f.add(0.2);
  for (int i = 0; i < 3; ++i) f.add(0.001);
  EXPECT_DOUBLE_EQ(f.estimate(), 0.001);
}

}  // namespace
}  // namespace edgefly::mpc
