// Clocks and RateLoop pacing (the state publisher's and relay's 100 Hz loops): the pacing decision
// is tested as a pure function on a simulated clock (catch-up and re-base exactly), and the real
// loop for what holds whatever the machine's load (never wakes early, deadlines a period apart
// unless an overrun was counted, an overrun counted after a long stall). No speed is asserted.
#include "edgefly/common/clock.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <limits>
#include <stdexcept>
#include <thread>
#include <vector>

namespace edgefly {
namespace {

constexpr TimeNs kMs = 1'000'000;
constexpr TimeNs kP = 10 * kMs;  // 100 Hz

TEST(CommonPace, OnTimeSleepsToTheDeadline) {
  const PaceStep s = pace(95 * kMs, 100 * kMs, kP);
  EXPECT_FALSE(s.overrun);
  EXPECT_EQ(s.sleep_until_ns, 100 * kMs);
  EXPECT_EQ(s.woke_for_ns, 100 * kMs);
  EXPECT_EQ(s.next_ns, 110 * kMs);
  const PaceStep exact = pace(100 * kMs, 100 * kMs, kP);  // at the deadline: no sleep needed
  EXPECT_FALSE(exact.overrun);
  EXPECT_EQ(exact.woke_for_ns, 100 * kMs);
  EXPECT_LE(exact.sleep_until_ns, 100 * kMs);
}

TEST(CommonPace, LessThanAPeriodLateCatchesUpOnTheSameGrid) {
  const PaceStep s = pace(107 * kMs, 100 * kMs, kP);
  EXPECT_FALSE(s.overrun);
  EXPECT_EQ(s.woke_for_ns, 100 * kMs);   // the tick stands for its own deadline
  EXPECT_LT(s.sleep_until_ns, 107 * kMs);  // and runs at once
  EXPECT_EQ(s.next_ns, 110 * kMs);       // the phase is kept: the next tick comes 3 ms later
  const PaceStep edge = pace(110 * kMs, 100 * kMs, kP);  // exactly one period late: still caught up
  EXPECT_FALSE(edge.overrun);
  EXPECT_EQ(edge.next_ns, 110 * kMs);
}

TEST(CommonPace, MoreThanAPeriodLateIsAnOverrunAndReBases) {
  const PaceStep s = pace(110 * kMs + 1, 100 * kMs, kP);
  EXPECT_TRUE(s.overrun);
  EXPECT_EQ(s.woke_for_ns, 110 * kMs + 1);
  EXPECT_EQ(s.next_ns, 120 * kMs + 1);
  EXPECT_LE(s.sleep_until_ns, 110 * kMs + 1);  // no sleep: the loop is late already
}

// A 100 Hz loop on a simulated clock: each tick works 1 ms; `stall[k]` adds to tick k's work.
struct Sim {
  std::vector<TimeNs> deadlines;
  std::vector<TimeNs> starts;
  int overruns = 0;
};
Sim simulate(int ticks, const std::vector<std::pair<int, TimeNs>>& stalls) {
  Sim sim;
  TimeNs now = 0, next = kP;
  for (int k = 0; k < ticks; ++k) {
    const PaceStep s = pace(now, next, kP);
    if (s.overrun) ++sim.overruns;
    now = std::max(now, s.sleep_until_ns);
    sim.deadlines.push_back(s.woke_for_ns);
    sim.starts.push_back(now);
    next = s.next_ns;
    now += kMs;
    for (const auto& [at, extra] : stalls)
      if (at == k) now += extra;
  }
  return sim;
}

TEST(CommonPace, AShortStallIsCaughtUpWithoutLosingATick) {
  const Sim sim = simulate(10, {{3, 15 * kMs}});  // tick 3 takes 16 ms: tick 4 starts 7 ms late
  EXPECT_EQ(sim.overruns, 0);
  for (int k = 0; k < 10; ++k) EXPECT_EQ(sim.deadlines[k], (k + 1) * kP) << k;  // every deadline kept
  EXPECT_EQ(sim.starts[4], 4 * kP + 16 * kMs);  // late, run at once
  EXPECT_EQ(sim.starts[5], 6 * kP);             // back on the grid one tick later
}

TEST(CommonPace, ALongStallSkipsTheMissedTicksAndCountsOneOverrun) {
  const Sim sim = simulate(10, {{3, 35 * kMs}});  // tick 3 takes 36 ms: more than a period behind
  EXPECT_EQ(sim.overruns, 1);
  const TimeNs resumed = 4 * kP + 36 * kMs;  // tick 4 starts when tick 3 ends
  EXPECT_EQ(sim.deadlines[4], resumed);      // the schedule re-bases there ...
  for (int k = 5; k < 10; ++k) EXPECT_EQ(sim.deadlines[k], resumed + (k - 4) * kP) << k;  // ... and keeps it
  for (int k = 5; k < 10; ++k) EXPECT_EQ(sim.starts[k], sim.deadlines[k]) << "not run back to back: " << k;
}

TEST(CommonRateLoop, RefusesARateThatIsNotOne) {
  for (double hz : {0.0, -100.0, std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(), 2e9})
    EXPECT_THROW(RateLoop{hz}, std::invalid_argument) << hz;
  EXPECT_EQ(RateLoop(100.0).period_ns(), 10'000'000);
  EXPECT_EQ(RateLoop(3.0).period_ns(), 333'333'333);
}

TEST(CommonRateLoop, NeverWakesBeforeItsDeadlineAndKeepsThePeriod) {
  RateLoop loop(50.0);  // 20 ms: a handful of ticks, whatever the load
  TimeNs prev = 0;
  std::uint64_t overruns = loop.overruns();
  for (int k = 0; k < 6; ++k) {
    const TimeNs d = loop.wait();
    EXPECT_GE(now_mono_ns(), d) << "tick " << k << " woke before its deadline";
    if (k > 0 && loop.overruns() == overruns) {
      EXPECT_EQ(d - prev, loop.period_ns()) << "tick " << k;
    }
    overruns = loop.overruns();
    prev = d;
  }
}

TEST(CommonRateLoop, AStallOfSeveralPeriodsCountsAnOverrunAndDoesNotSleep) {
  RateLoop loop(100.0);
  const TimeNs d0 = loop.wait();
  const std::uint64_t before = loop.overruns();
  std::this_thread::sleep_for(std::chrono::milliseconds(35));  // at least 3.5 periods
  const TimeNs called = now_mono_ns();
  const TimeNs d1 = loop.wait();
  EXPECT_EQ(loop.overruns(), before + 1);
  EXPECT_GE(d1, called);        // re-based on "now", not on the missed grid
  EXPECT_GE(d1 - d0, 3 * loop.period_ns());
  const TimeNs d2 = loop.wait();  // the schedule continues from there
  if (loop.overruns() == before + 1) {
    EXPECT_EQ(d2 - d1, loop.period_ns());
  }
}

TEST(CommonClock, WallIsTheRealtimeClockAndMonoNeverGoesBack) {
  const auto sys = std::chrono::duration_cast<std::chrono::nanoseconds>(
                       std::chrono::system_clock::now().time_since_epoch()).count();
  EXPECT_LT(std::abs(now_wall_ns() - sys), 1'000'000'000) << "CLOCK_REALTIME vs system_clock";
  const auto steady = std::chrono::duration_cast<std::chrono::nanoseconds>(
                          std::chrono::steady_clock::now().time_since_epoch()).count();
  EXPECT_LT(std::abs(now_mono_ns() - steady), 1'000'000'000) << "CLOCK_MONOTONIC vs steady_clock";
  TimeNs last = now_mono_ns();
  for (int i = 0; i < 10000; ++i) {
    const TimeNs t = now_mono_ns();
    ASSERT_GE(t, last);
    last = t;
  }
  // The two clocks are different clocks: realtime is since 1970, monotonic since boot.
  EXPECT_GT(now_wall_ns() - now_mono_ns(), 1'000'000'000LL * 86400 * 365 * 30);
}

TEST(CommonClock, SecondsAndNanosecondsConvert) {
  EXPECT_EQ(s_to_ns(1.5), 1'500'000'000);
  EXPECT_EQ(s_to_ns(0.01), 10'000'000);
  EXPECT_EQ(s_to_ns(-0.25), -250'000'000);
  EXPECT_EQ(s_to_ns(0.0), 0);
  EXPECT_DOUBLE_EQ(ns_to_s(250'000'000), 0.25);
  EXPECT_DOUBLE_EQ(ns_to_s(-1'000'000'000), -1.0);
  // A wall stamp of today (~1.8e18 ns) keeps microseconds through a double round trip.
  const TimeNs stamp = 1'797'000'000'123'456'000;
  EXPECT_NEAR(static_cast<double>(s_to_ns(ns_to_s(stamp)) - stamp), 0.0, 1000.0);
}

}  // namespace
}  // namespace edgefly
