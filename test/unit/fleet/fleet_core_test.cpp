// Unit tests of the fleet core: layout, deadline accounting, EDF queue, CPU lists and placement.
#include "edgefly/common/params.hpp"
#include "edgefly/fleet/deadline_monitor.hpp"
#include "edgefly/fleet/layout.hpp"
#include "edgefly/fleet/ready_queue.hpp"
#include "edgefly/fleet/scheduling.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <stdexcept>
#include <optional>
#include <thread>
#include <vector>

namespace edgefly::fleet {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr TimeNs kPeriod = 10'000'000;  // 100 Hz

TEST(FleetLayout, NamespacesAltitudesAndPhasesOfAShard) {
  LayoutParams p;
  p.vehicles = 4;
  p.first_vehicle = 5;
  p.fleet_size = 8;
  p.altitude_step_m = 0.5;
  const auto v = layout(p);
  ASSERT_EQ(v.size(), 4u);
  EXPECT_EQ(v[0].ns, "uav5");
  EXPECT_EQ(v[3].ns, "uav8");
  EXPECT_DOUBLE_EQ(v[0].altitude_offset_m, 2.0);  // (5 - 1) * 0.5
  EXPECT_NEAR(v[0].phase_rad, kPi, 1e-12);        // 2 pi 4 / 8
  EXPECT_NEAR(v[3].phase_rad, 2 * kPi * 7 / 8, 1e-12);
}

TEST(FleetLayout, PhaseShiftOffGivesEqualPhases) {
  LayoutParams p;
  p.vehicles = 3;
  p.phase_shift = false;
  for (const auto& s : layout(p)) EXPECT_EQ(s.phase_rad, 0.0);
}

TEST(FleetLayout, RejectsAFleetSmallerThanTheShard) {
  LayoutParams p;
  p.vehicles = 4;
  p.first_vehicle = 3;
  p.fleet_size = 5;  // last index is 6
  EXPECT_THROW(layout(p), std::invalid_argument);
  params::Table t;
  bind(t, p, true);
  const auto errors = t.validate();
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_NE(errors[0].find("fleet.fleet_size"), std::string::npos);
}

TEST(FleetLayout, RotationKeepsRadiusAltitudeAndSpeed) {
  ReferenceSample s;
  s.p_W = {3.0, 0.0, 2.5};  // on a 2 m circle about (1, 0)
  s.v_W = {0.0, 0.6, 0.1};
  s.a_W = {-0.2, 0.0, 0.0};
  s.yaw_rad = 0.3;
  const Eigen::Vector2d c(1.0, 0.0);
  ReferenceSample r = s;
  rotate_sample(r, c, kPi / 2, /*rotate_yaw=*/false);
  EXPECT_NEAR(r.p_W.x(), 1.0, 1e-12);
  EXPECT_NEAR(r.p_W.y(), 2.0, 1e-12);
  EXPECT_DOUBLE_EQ(r.p_W.z(), 2.5);
  EXPECT_NEAR(r.v_W.x(), -0.6, 1e-12);
  EXPECT_NEAR(r.v_W.y(), 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(r.v_W.z(), 0.1);
  EXPECT_NEAR(r.a_W.y(), -0.2, 1e-12);
  EXPECT_DOUBLE_EQ(r.yaw_rad, 0.3);  // constant heading stays constant
  ReferenceSample t = s;
  rotate_sample(t, c, kPi / 2, /*rotate_yaw=*/true);
  EXPECT_NEAR(t.yaw_rad, 0.3 + kPi / 2, 1e-12);
}

TEST(FleetDeadline, ClassifiesOnTimeLateAndMissed) {
  DeadlineMonitor m(kPeriod);
  for (int k = 0; k < 4; ++k) m.on_cycle(k * kPeriod, true);
  m.on_command(0, 3'000'000);                    // 3 ms: on time
  m.on_command(kPeriod, kPeriod + 12'000'000);   // 12 ms: late
  m.on_command(kPeriod, kPeriod + 1'000'000);    // a second answer does not improve it
  // cycle 2 never answered; cycle 3 still within its period at the end: dropped
  m.finish(3 * kPeriod + 5'000'000);
  const auto& c = m.counts();
  EXPECT_EQ(c.cycles, 3u);
  EXPECT_EQ(c.on_time, 1u);
  EXPECT_EQ(c.late, 1u);
  EXPECT_EQ(c.missed, 1u);
  EXPECT_EQ(c.misses(), 2u);
  EXPECT_NEAR(c.miss_fraction(), 2.0 / 3.0, 1e-12);
}

TEST(FleetDeadline, WarmupCyclesAreNotCountedAndTheRingEvictsOldest) {
  DeadlineMonitor m(kPeriod, 8);
  for (int k = 0; k < 100; ++k) {
    m.on_cycle(k * kPeriod, k >= 50);  // first half: warm-up
    if (k % 10 != 0) m.on_command(k * kPeriod, k * kPeriod + 2'000'000);
  }
  m.finish(200 * kPeriod);
  EXPECT_EQ(m.counts().cycles, 50u);
  EXPECT_EQ(m.counts().missed, 5u);  // k = 50, 60, 70, 80, 90
  EXPECT_EQ(m.counts().on_time, 45u);
}

TEST(FleetDeadline, IgnoresAnswersForUnknownStamps) {
  DeadlineMonitor m(kPeriod);
  m.on_cycle(kPeriod, true);
  m.on_command(kPeriod / 2, kPeriod);  // never published
  m.finish(10 * kPeriod);
  EXPECT_EQ(m.counts().missed, 1u);
}

TEST(FleetReadyQueue, ServesEarliestDeadlineFirst) {
  ReadyQueue q(4);
  EXPECT_TRUE(q.push(0, 300));
  EXPECT_TRUE(q.push(1, 100));
  EXPECT_TRUE(q.push(2, 200));
  EXPECT_TRUE(q.push(3, 100));  // tie: lower slot first
  EXPECT_FALSE(q.push(4, 50));  // full
  EXPECT_EQ(q.pop(std::chrono::milliseconds(1)), 1);
  EXPECT_EQ(q.pop(std::chrono::milliseconds(1)), 3);
  EXPECT_EQ(q.pop(std::chrono::milliseconds(1)), 2);
  EXPECT_EQ(q.pop(std::chrono::milliseconds(1)), 0);
  EXPECT_FALSE(q.pop(std::chrono::milliseconds(1)).has_value());
}

// The wake-up tests: a worker blocked in pop() with a 10 s timeout must return because of the push
// or close, within 1 s of it. (condition_variable::wait_for re-checks its predicate at the timeout,
// so without a notify the pop still returns the item, 10 s later: only the time tells them apart.)
using Clock = std::chrono::steady_clock;
constexpr auto kPopTimeout = std::chrono::seconds(10);
constexpr double kWakeBound_ms = 1000.0;
double ms_between(Clock::time_point from, Clock::time_point to) {
  return std::chrono::duration<double, std::milli>(to - from).count();
}

// Starts `n` workers blocked in pop(); each records what it got and when it returned.
struct Workers {
  ReadyQueue& q;
  std::vector<std::optional<int>> got;
  std::vector<Clock::time_point> returned;
  std::vector<std::thread> threads;
  std::atomic<int> started{0};
  Workers(ReadyQueue& queue, int n) : q(queue), got(n), returned(n) {
    for (int i = 0; i < n; ++i)
      threads.emplace_back([this, i] {
        started.fetch_add(1);
        got[i] = q.pop(kPopTimeout);
        returned[i] = Clock::now();
      });
    while (started.load() < n) std::this_thread::yield();
    // No event says "blocked in wait": give the workers time to get there. Had one not, its pop
    // would find the item at once, and the test could only pass wrongly, never fail wrongly.
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  void join() {
    for (auto& t : threads) t.join();
  }
};

TEST(FleetReadyQueue, APushWakesAWaitingWorker) {
  ReadyQueue q(2);
  Workers w(q, 1);
  const auto pushed = Clock::now();
  ASSERT_TRUE(q.push(1, 5));
  w.join();
  EXPECT_EQ(w.got[0], 1);
  EXPECT_LT(ms_between(pushed, w.returned[0]), kWakeBound_ms) << "the pop returned on its own timeout, not on the push";
}

TEST(FleetReadyQueue, EachPushWakesOneOfTheWaitingWorkers) {
  ReadyQueue q(2);
  Workers w(q, 2);
  const auto pushed = Clock::now();
  ASSERT_TRUE(q.push(7, 5));
  ASSERT_TRUE(q.push(8, 6));
  w.join();
  EXPECT_TRUE((w.got[0] == 7 && w.got[1] == 8) || (w.got[0] == 8 && w.got[1] == 7));
  for (int i = 0; i < 2; ++i) EXPECT_LT(ms_between(pushed, w.returned[i]), kWakeBound_ms) << "worker " << i;
}

TEST(FleetReadyQueue, CloseWakesEveryBlockedWorker) {
  ReadyQueue q(1);
  Workers w(q, 3);
  const auto closed = Clock::now();
  q.close();
  w.join();
  for (int i = 0; i < 3; ++i) {
    EXPECT_FALSE(w.got[i].has_value()) << "worker " << i;
    EXPECT_LT(ms_between(closed, w.returned[i]), kWakeBound_ms) << "worker " << i << " returned on its own timeout, not on close";
  }
  EXPECT_FALSE(q.push(0, 1));
  EXPECT_FALSE(q.pop(std::chrono::milliseconds(1)).has_value());
}

TEST(FleetSched, ParsesCpuLists) {
  EXPECT_EQ(parse_cpu_list(""), std::vector<int>{});
  EXPECT_EQ(parse_cpu_list("1"), std::vector<int>{1});
  EXPECT_EQ(parse_cpu_list("0, 2-4,7"), (std::vector<int>{0, 2, 3, 4, 7}));
  EXPECT_THROW(parse_cpu_list("a"), std::invalid_argument);
  EXPECT_THROW(parse_cpu_list("3-1"), std::invalid_argument);
  EXPECT_THROW(parse_cpu_list("-1"), std::invalid_argument);
}

TEST(FleetSched, ConfigNamesBadKeys) {
  SchedParams p;
  params::Table t;
  bind(t, p);
  ASSERT_TRUE(t.set("sched.worker_cpus=\"0,x\"").empty());
  ASSERT_TRUE(t.set("sched.policy=fifo").empty());
  const auto errors = t.validate();
  ASSERT_EQ(errors.size(), 2u);
  const std::string all = params::join(errors);
  EXPECT_NE(all.find("sched.worker_cpus"), std::string::npos);
  EXPECT_NE(all.find("sched.priority"), std::string::npos);
}

TEST(FleetSched, PinsTheCallingThread) {
  std::string error = "not run";
  int cpu = -2;
  std::thread t([&] {
    error = pin_current_thread({0});
    // Spin briefly so the scheduler has moved us if it had to.
    volatile double x = 0;
    for (int i = 0; i < 100000; ++i) x = x + std::sqrt(static_cast<double>(i));
    cpu = current_cpu();
  });
  t.join();
  EXPECT_EQ(error, "");
  EXPECT_EQ(cpu, 0);
}

TEST(FleetSched, ThreadCpuTimeGrowsWithWork) {
  const double a = thread_cpu_s();
  volatile double x = 0;
  for (int i = 0; i < 2000000; ++i) x = x + std::sqrt(static_cast<double>(i));
  EXPECT_GT(thread_cpu_s(), a);
}

}  // namespace
}  // namespace edgefly::fleet
