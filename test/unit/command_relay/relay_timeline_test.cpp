// The failsafe state machine against a table of timelines: a 100 Hz MPC whose commands are delayed,
// lost, reordered, corrupted or duplicated; a tick every 10 ms checks the state and the output
// (thrust, roll, pitch, yaw rate) against what each state must produce, rate limits included.
#include "relay_test_support.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>

namespace edgefly::relay {
namespace {

using test::kMs;

enum class Out {
  kZero,     // disarmed/idle: everything 0
  kPlan,     // the newest good command's plan at step floor((now - start) / dt)
  kHover,    // position hold at the target the vehicle sits on: thrust g, level, no yaw rate
  kDescend,  // LAND at the target: level, thrust g - kd_z rate - kp_z rate tau (clamped)
};

enum class Kind { kGood, kBad, kSafe };  // kBad: the relay must reject it

struct Arrival {
  TimeNs arrive_ns;
  MpcCommand cmd;
  Kind kind;
};

struct Segment {
  int from_ms, to_ms;  // [from, to)
  RelayState state;
  Out out;
};

struct Counts {
  std::uint64_t stale = 0, order = 0, nonfinite = 0, range = 0, coverage = 0, safe = 0;
  std::uint64_t state_changes = 0, switches = 0;
};

// Maps nominal command j (generated at gen_ms = 5 + 10 j, arriving 30 ms later) to what arrives.
using Mutator = std::function<std::vector<Arrival>(int j, int gen_ms, Arrival nominal)>;

struct Timeline {
  std::string name;
  int end_ms;
  Mutator mutate;
  std::vector<Segment> expect;
  Counts counts;
  std::function<void(Params&)> tweak = [](Params&) {};
};

void PrintTo(const Timeline& t, std::ostream* os) { *os << t.name; }

bool in(int gen_ms, int from, int to) { return gen_ms >= from && gen_ms < to; }

std::vector<Arrival> keep(Arrival a) { return {std::move(a)}; }

// ---- the table -------------------------------------------------------------------------------
const std::vector<Segment> kShortLoss = {{0, 40, RelayState::kWait, Out::kZero},
                                         {40, 380, RelayState::kNominal, Out::kPlan},
                                         {380, 460, RelayState::kCoast, Out::kPlan},
                                         {460, 1000, RelayState::kNominal, Out::kPlan}};
const std::vector<Segment> kAllNominal = {{0, 40, RelayState::kWait, Out::kZero},
                                          {40, 100000, RelayState::kNominal, Out::kPlan}};

std::vector<Timeline> timelines() {
  std::vector<Timeline> t;
  t.push_back({"fresh", 700, [](int, int, Arrival a) { return keep(a); }, kAllNominal, {0, 0, 0, 0, 0, 0, 1, 0}});
  // Last good arrival 325 ms; not fresh from 380 (55 ms > 50 ms) -> COAST; commands again from 435,
  // the third consecutive (455) brings NOMINAL back at the 460 tick.
  t.push_back({"lost 100 ms",
               700,
               [](int, int gen, Arrival a) { return in(gen, 300, 400) ? std::vector<Arrival>{} : keep(a); },
               kShortLoss,
               {0, 0, 0, 0, 0, 0, 3, 0}});
  // COAST 380 .. 680 (at most 0.3 s), FALLBACK from 690 for 0.5 s, LAND from 1200; recovery at 2360.
  const std::vector<Segment> long_loss = {{0, 40, RelayState::kWait, Out::kZero},
                                          {40, 380, RelayState::kNominal, Out::kPlan},
                                          {380, 690, RelayState::kCoast, Out::kPlan},
                                          {690, 1200, RelayState::kFallback, Out::kHover},
                                          {1200, 2360, RelayState::kLand, Out::kDescend},
                                          {2360, 3000, RelayState::kNominal, Out::kPlan}};
  auto lose_2s = [](int, int gen, Arrival a) { return in(gen, 300, 2300) ? std::vector<Arrival>{} : keep(a); };
  t.push_back({"lost 2 s, recovered", 2700, lose_2s, long_loss, {0, 0, 0, 0, 0, 0, 5, 0}});
  std::vector<Segment> no_recovery(long_loss.begin(), long_loss.end() - 1);
  no_recovery.back().to_ms = 3000;
  t.push_back({"lost 2 s, land_recovery=false", 2700, lose_2s, no_recovery, {0, 0, 0, 0, 0, 0, 4, 0},
               [](Params& p) { p.failsafe.land_recovery = false; }});
  // 250 ms late (> max_age 200 ms): rejected as stale, the vehicle coasts as if they were lost.
  t.push_back({"late",
               700,
               [](int, int gen, Arrival a) {
                 if (in(gen, 300, 400)) a.arrive_ns = (gen + 250) * kMs, a.kind = Kind::kBad;
                 return keep(a);
               },
               kShortLoss,
               {10, 0, 0, 0, 0, 0, 3, 0}});
  t.push_back({"jitter within limits",
               700,
               [](int j, int gen, Arrival a) {
                 a.arrive_ns = (gen + 22 + 4 * (j % 3)) * kMs;
                 return keep(a);
               },
               {{0, 30, RelayState::kWait, Out::kZero}, {30, 1000, RelayState::kNominal, Out::kPlan}},  // first at 27 ms
               {0, 0, 0, 0, 0, 0, 1, 0}});
  // Odd commands 47 ms late are overtaken by the next one: rejected (order), no state change.
  t.push_back({"reordered",
               700,
               [](int j, int gen, Arrival a) {
                 if (in(gen, 300, 500) && j % 2 == 1) a.arrive_ns = (gen + 47) * kMs, a.kind = Kind::kBad;
                 return keep(a);
               },
               kAllNominal,
               {0, 10, 0, 0, 0, 0, 1, 0}});
  t.push_back({"NaN in the plan",
               700,
               [](int, int gen, Arrival a) {
                 if (in(gen, 300, 400)) a.cmd.plan[50].roll_rad = std::numeric_limits<double>::quiet_NaN(), a.kind = Kind::kBad;
                 return keep(a);
               },
               kShortLoss,
               {0, 0, 10, 0, 0, 0, 3, 0}});
  t.push_back({"duplicate",
               700,
               [](int, int gen, Arrival a) {
                 if (!in(gen, 300, 500)) return keep(a);
                 Arrival dup = a;
                 dup.arrive_ns += 2 * kMs;
                 dup.kind = Kind::kBad;
                 return std::vector<Arrival>{a, dup};
               },
               kAllNominal,
               {0, 20, 0, 0, 0, 0, 1, 0}});
  t.push_back({"out of range",
               700,
               [](int, int gen, Arrival a) {
                 if (in(gen, 300, 400)) a.cmd.plan[10].thrust_mps2 = 30.0, a.kind = Kind::kBad;  // > thrust_max 20
                 return keep(a);
               },
               kShortLoss,
               {0, 0, 0, 10, 0, 0, 3, 0}});
  t.push_back({"plan not covering now",
               700,
               [](int, int gen, Arrival a) {
                 if (in(gen, 300, 400)) a.cmd.plan.resize(2), a.kind = Kind::kBad;  // covers 20 ms, arrives after 30
                 return keep(a);
               },
               kShortLoss,
               {0, 0, 0, 0, 10, 0, 3, 0}});
  t.push_back({"safe-plan status",
               700,
               [](int, int gen, Arrival a) {
                 if (in(gen, 300, 400)) a.cmd.status = static_cast<std::uint8_t>(CommandStatus::kSafePlan), a.kind = Kind::kSafe;
                 return keep(a);
               },
               kShortLoss,
               {0, 0, 0, 0, 0, 10, 3, 0}});
  // Two replicas solve the same odometry; b's copy is 3 ms behind (order). When a dies, b flies on.
  t.push_back({"redundant replicas, failover",
               700,
               [](int j, int gen, Arrival a) {
                 Arrival b = a;
                 b.cmd.controller_id = "mpc-b";
                 b.cmd.seq = 1000 + static_cast<std::uint64_t>(j);
                 for (auto& u : b.cmd.plan) u.yaw_rate_rad_s = 1e-3 * static_cast<double>(b.cmd.seq % 1000);
                 b.arrive_ns += 3 * kMs;
                 if (gen >= 300) return keep(b);
                 b.kind = Kind::kBad;
                 return std::vector<Arrival>{a, b};
               },
               kAllNominal,
               {0, 30, 0, 0, 0, 0, 1, 1}});
  return t;
}

// ---- the harness ---------------------------------------------------------------------------
double toward(double from, double to, double step) { return from + std::clamp(to - from, -step, step); }

void run(const Timeline& tl) {
  SCOPED_TRACE(tl.name);
  Params p = test::test_params();
  tl.tweak(p);
  Relay relay(p, test::kHost);
  const Eigen::Vector3d hold(0.0, 0.0, 2.0);
  relay.on_reference_point(hold, 0.0);

  std::vector<Arrival> arrivals;
  for (int j = 0;; ++j) {
    const int gen = 5 + 10 * j;
    if (gen >= tl.end_ms) break;
    Arrival a{(gen + 30) * kMs, test::nominal_command("mpc-a", static_cast<std::uint64_t>(j + 1), gen * kMs), Kind::kGood};
    for (auto& x : tl.mutate(j, gen, a)) arrivals.push_back(std::move(x));
  }
  std::stable_sort(arrivals.begin(), arrivals.end(),
                   [](const Arrival& l, const Arrival& r) { return l.arrive_ns < r.arrive_ns; });

  const double m = p.vehicle.mass_kg, g = kGravity_mps2;
  PlanStep prev;  // the previous output (mass-normalised), for the rate-limit model
  prev.thrust_mps2 = 0.0;
  std::size_t next = 0;
  const MpcCommand* played = nullptr;
  std::uint64_t expect_accepted = 0;
  int mismatches = 0;
  for (int t_ms = 0; t_ms <= tl.end_ms && mismatches < 5; t_ms += 10) {
    const TimeNs now = t_ms * kMs;
    for (; next < arrivals.size() && arrivals[next].arrive_ns <= now; ++next) {
      const Arrival& a = arrivals[next];
      const CommandResult r = relay.on_command(a.cmd, a.arrive_ns);
      EXPECT_EQ(r.verdict.accepted(), a.kind != Kind::kBad) << "command " << a.cmd.controller_id << "#" << a.cmd.seq
                                                            << " at " << a.arrive_ns / kMs << " ms: " << r.verdict.detail;
      if (a.kind == Kind::kGood) played = &a.cmd;
      if (a.kind != Kind::kBad) ++expect_accepted;
    }
    relay.on_odometry(test::odom_at(now, hold), now);
    const AttitudeThrustCommand out = relay.tick(now);

    const auto seg = std::find_if(tl.expect.begin(), tl.expect.end(),
                                  [&](const Segment& s) { return t_ms >= s.from_ms && t_ms < s.to_ms; });
    ASSERT_NE(seg, tl.expect.end()) << "no expectation at " << t_ms << " ms";
    if (relay.state() != seg->state) {
      ADD_FAILURE() << "t=" << t_ms << " ms: state " << to_string(relay.state()) << ", expected " << to_string(seg->state);
      ++mismatches;
    }
    PlanStep target;
    target.thrust_mps2 = g;
    switch (seg->out) {
      case Out::kZero:
        target = PlanStep{};
        target.thrust_mps2 = 0.0;
        break;
      case Out::kPlan: {
        ASSERT_NE(played, nullptr);
        const auto k = static_cast<std::size_t>((now - played->plan_start_ns) / (10 * kMs));
        target = played->plan[std::min<std::size_t>(k, played->plan.size() - 1)];
        break;
      }
      case Out::kHover:
        break;
      case Out::kDescend: {
        const double tau = (t_ms - seg->from_ms) * 1e-3;
        target.thrust_mps2 = std::clamp(g - p.fallback.kp_z * p.land.rate_mps * tau - p.fallback.kd_z * p.land.rate_mps,
                                        p.vehicle.thrust_min_mps2, p.vehicle.thrust_max_mps2);
        break;
      }
    }
    PlanStep want = target;
    if (seg->out != Out::kZero) {  // the relay's limiter, modelled independently
      want.thrust_mps2 = toward(prev.thrust_mps2, target.thrust_mps2, p.vehicle.thrust_rate_mps3 * 0.01);
      want.roll_rad = toward(prev.roll_rad, target.roll_rad, p.vehicle.tilt_rate_rad_s * 0.01);
      want.pitch_rad = toward(prev.pitch_rad, target.pitch_rad, p.vehicle.tilt_rate_rad_s * 0.01);
    }
    const double err = std::max({std::fabs(out.thrust_n - m * want.thrust_mps2), std::fabs(out.roll_rad - want.roll_rad),
                                 std::fabs(out.pitch_rad - want.pitch_rad),
                                 std::fabs(out.yaw_rate_rad_s - want.yaw_rate_rad_s)});
    if (err > 1e-9) {
      ADD_FAILURE() << "t=" << t_ms << " ms (" << to_string(relay.state()) << "): output thrust " << out.thrust_n
                    << " N roll " << out.roll_rad << " pitch " << out.pitch_rad << " yaw rate " << out.yaw_rate_rad_s
                    << ", expected " << m * want.thrust_mps2 << " N, " << want.roll_rad << ", " << want.pitch_rad << ", "
                    << want.yaw_rate_rad_s;
      ++mismatches;
    }
    prev = {out.thrust_n / m, out.roll_rad, out.pitch_rad, out.yaw_rate_rad_s};
  }
  const RelayCounters& c = relay.counters();
  EXPECT_EQ(c.accepted, expect_accepted);
  EXPECT_EQ(c.safe_plan, tl.counts.safe);
  EXPECT_EQ(c.rejected_by(RejectReason::kStale), tl.counts.stale);
  EXPECT_EQ(c.rejected_by(RejectReason::kOrder), tl.counts.order);
  EXPECT_EQ(c.rejected_by(RejectReason::kNonFinite), tl.counts.nonfinite);
  EXPECT_EQ(c.rejected_by(RejectReason::kRange), tl.counts.range);
  EXPECT_EQ(c.rejected_by(RejectReason::kCoverage), tl.counts.coverage);
  EXPECT_EQ(relay.state_changes(), tl.counts.state_changes);
  EXPECT_EQ(relay.controller_switches(), tl.counts.switches);
  EXPECT_EQ(c.odom_rejected, 0u);
}

class CommandRelayTimeline : public ::testing::TestWithParam<Timeline> {};

TEST_P(CommandRelayTimeline, StateAndOutputAtEveryTick) { run(GetParam()); }

INSTANTIATE_TEST_SUITE_P(Table, CommandRelayTimeline, ::testing::ValuesIn(timelines()),
                         [](const ::testing::TestParamInfo<Timeline>& info) {
                           std::string n;
                           for (char ch : info.param.name) n += std::isalnum(static_cast<unsigned char>(ch)) ? ch : '_';
                           return n;
                         });

TEST(CommandRelayTimelineTable, CoversEveryRequiredCase) {
  std::vector<std::string> names;
  for (const auto& t : timelines()) names.push_back(t.name);
  for (const char* required : {"fresh", "late", "lost 100 ms", "lost 2 s, recovered", "reordered", "NaN in the plan",
                               "duplicate", "out of range", "plan not covering now", "safe-plan status"})
    EXPECT_NE(std::find(names.begin(), names.end(), required), names.end()) << required;
}

}  // namespace
}  // namespace edgefly::relay
