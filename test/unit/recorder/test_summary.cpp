// The summary.json figures the verdicts read: tracking error after settle, the complete-chain
// fraction, the longest command gap. Each carries the count it is over; over nothing it is NaN.
#include "edgefly/recorder/summary.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace edgefly::recorder {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr TimeNs kMs = 1'000'000;
constexpr TimeNs kS = 1'000'000'000;
constexpr TimeNs kLead = 20 * kMs;  // the recorder's: a reference grid point at most 20 ms after the stamp

using Odom = std::vector<std::pair<TimeNs, Eigen::Vector3d>>;
using Ref = std::map<TimeNs, Eigen::Vector3d>;

TEST(RecorderTracking, NothingRecordedHasNoErrorNotZero) {
  const Tracking none = tracking_errors({}, {}, 0, 6.0, kLead);
  EXPECT_TRUE(none.points.empty());
  EXPECT_EQ(none.error_m.count, 0u);
  EXPECT_TRUE(std::isnan(none.error_m.rms));
  EXPECT_EQ(none.error_after_settle_m.count, 0u);
  EXPECT_TRUE(std::isnan(none.error_after_settle_m.rms));
  EXPECT_TRUE(std::isnan(none.error_after_settle_m.max));
  // Odometry but no reference: still no error.
  const Tracking no_ref = tracking_errors({{kS, Eigen::Vector3d(1, 2, 3)}}, {}, 0, 6.0, kLead);
  EXPECT_TRUE(no_ref.points.empty());
  EXPECT_EQ(no_ref.error_m.count, 0u);
}

TEST(RecorderTracking, ComparesWithTheFirstReferencePointAtOrAfterTheStamp) {
  const Ref ref{{0, Eigen::Vector3d(0, 0, 0)}, {10 * kMs, Eigen::Vector3d(3, 4, 0)}, {20 * kMs, Eigen::Vector3d(0, 0, 9)}};
  const Odom odom{{5 * kMs, Eigen::Vector3d(0, 0, 0)},    // -> the 10 ms point: error 5
                  {10 * kMs, Eigen::Vector3d(3, 4, 1)},   // exactly on the 10 ms point: error 1
                  {21 * kMs, Eigen::Vector3d(0, 0, 0)}};  // after the last point: no reference
  const Tracking t = tracking_errors(odom, ref, 0, 0.0, kLead);
  ASSERT_EQ(t.points.size(), 2u);
  EXPECT_EQ(t.points[0].t_ns, 5 * kMs);
  EXPECT_EQ(t.points[0].ref_W, Eigen::Vector3d(3, 4, 0));
  EXPECT_DOUBLE_EQ(t.points[0].error_m, 5.0);
  EXPECT_DOUBLE_EQ(t.points[1].error_m, 1.0);
  EXPECT_EQ(t.error_m.count, 2u);
  EXPECT_DOUBLE_EQ(t.error_m.rms, std::sqrt((25.0 + 1.0) / 2.0));
  EXPECT_DOUBLE_EQ(t.error_m.max, 5.0);
}

TEST(RecorderTracking, AReferenceFurtherAheadThanTheLeadIsNone) {
  const Ref ref{{100 * kMs, Eigen::Vector3d(1, 0, 0)}};
  const Odom odom{{100 * kMs - kLead, Eigen::Vector3d::Zero()},        // exactly the lead: kept
                  {100 * kMs - kLead - 1, Eigen::Vector3d::Zero()}};  // 1 ns more: left out
  const Tracking t = tracking_errors(odom, ref, 0, 0.0, kLead);
  ASSERT_EQ(t.points.size(), 1u);
  EXPECT_EQ(t.points[0].t_ns, 100 * kMs - kLead);
}

TEST(RecorderTracking, AfterSettleStartsSettleSecondsAfterTheFirstReference) {
  const TimeNs first = 2 * kS;
  Ref ref;
  Odom odom;
  for (TimeNs t = first; t <= first + 10 * kS; t += 10 * kMs) {
    ref[t] = Eigen::Vector3d(0, 0, 1);
    // 3 m off before settle, 0.5 m off after it: the two statistics must not mix.
    odom.emplace_back(t, Eigen::Vector3d(0, 0, t < first + 6 * kS ? 4.0 : 1.5));
  }
  odom.emplace_back(first + 6 * kS - 1, Eigen::Vector3d(0, 0, 4.0));  // 1 ns before settle
  const Tracking t = tracking_errors(odom, ref, first, 6.0, kLead);
  EXPECT_EQ(t.error_m.count, odom.size());
  EXPECT_EQ(t.error_after_settle_m.count, 401u);  // 6.00 s .. 10.00 s every 10 ms
  EXPECT_DOUBLE_EQ(t.error_after_settle_m.rms, 0.5);
  EXPECT_DOUBLE_EQ(t.error_after_settle_m.max, 0.5);
  EXPECT_DOUBLE_EQ(t.error_m.max, 3.0);
  for (const auto& p : t.points) EXPECT_EQ(p.after_settle, p.t_ns >= first + 6 * kS) << p.t_ns;
}

TEST(RecorderTracking, WithoutAFirstReferenceNothingIsAfterSettle) {
  const Ref ref{{kS, Eigen::Vector3d::Zero()}};
  const Tracking t = tracking_errors({{kS, Eigen::Vector3d(0, 2, 0)}}, ref, 0, 0.0, kLead);
  EXPECT_EQ(t.error_m.count, 1u);
  EXPECT_DOUBLE_EQ(t.error_m.rms, 2.0);
  EXPECT_EQ(t.error_after_settle_m.count, 0u);  // a run that never settled has no "after settle" RMS, not 0
  EXPECT_TRUE(std::isnan(t.error_after_settle_m.rms));
}

TEST(RecorderChain, CompleteMeansAllFourLegsMeasured) {
  EXPECT_TRUE(chain_complete(0.2, 0.1, 0.3, 0.6));
  EXPECT_TRUE(chain_complete(0.0, 0.0, 0.0, 0.0));
  EXPECT_FALSE(chain_complete(kNaN, 0.1, 0.3, 0.6));
  EXPECT_FALSE(chain_complete(0.2, kNaN, 0.3, 0.6));
  EXPECT_FALSE(chain_complete(0.2, 0.1, kNaN, 0.6));
  EXPECT_FALSE(chain_complete(0.2, 0.1, 0.3, kNaN));
  EXPECT_FALSE(chain_complete(0.2, 0.1, kInf, 0.6));
}

TEST(RecorderChain, FractionOverNoCommandIsNaNNotZero) {
  const ChainStats none = chain_fraction(0, 0);
  EXPECT_EQ(none.commands, 0u);
  EXPECT_TRUE(std::isnan(none.fraction));
  const ChainStats some = chain_fraction(10, 7);
  EXPECT_EQ(some.commands, 10u);
  EXPECT_EQ(some.complete, 7u);
  EXPECT_DOUBLE_EQ(some.fraction, 0.7);
  EXPECT_DOUBLE_EQ(chain_fraction(4, 0).fraction, 0.0);  // commands, none timed: a real 0
  EXPECT_THROW(chain_fraction(3, 4), std::invalid_argument);
}

TEST(RecorderChain, CountsOnlyCompleteChainsOfCommandsSeen) {
  const std::set<CommandKey> seen{{"mpc-a", 1}, {"mpc-a", 2}, {"mpc-a", 3}, {"mpc-b", 1}};
  const std::set<CommandKey> complete{{"mpc-a", 1}, {"mpc-a", 3}, {"mpc-c", 9}};  // mpc-c#9 was never seen
  const ChainStats c = chain_fraction(seen, complete);
  EXPECT_EQ(c.commands, 4u);
  EXPECT_EQ(c.complete, 2u);
  EXPECT_DOUBLE_EQ(c.fraction, 0.5);
  EXPECT_TRUE(std::isnan(chain_fraction(std::set<CommandKey>{}, complete).fraction));
}

TEST(RecorderGap, FewerThanTwoCommandsHaveNoGap) {
  for (const auto& stamps : {std::vector<TimeNs>{}, std::vector<TimeNs>{5 * kS}}) {
    const GapStats g = max_gap(stamps);
    EXPECT_EQ(g.intervals, 0u);
    EXPECT_TRUE(std::isnan(g.max_ms));
  }
  const GapStats two = max_gap({kS, kS + 10 * kMs});
  EXPECT_EQ(two.intervals, 1u);
  EXPECT_DOUBLE_EQ(two.max_ms, 10.0);
}

TEST(RecorderGap, IsTheLongestIntervalInStampOrder) {
  // Arrival order 0, 30, 10, 20, 100 ms: in time order the gaps are 10, 10, 10, 70 ms; taken in
  // arrival order they would be 30, -20, 10, 80 (a late stamp would inflate the gap).
  const GapStats g = max_gap({0, 30 * kMs, 10 * kMs, 20 * kMs, 100 * kMs});
  EXPECT_EQ(g.intervals, 4u);
  EXPECT_DOUBLE_EQ(g.max_ms, 70.0);
  const GapStats late = max_gap({0, 50 * kMs, 10 * kMs, 60 * kMs});  // in time: 10, 40, 10 (arrival: 50, -40, 50)
  EXPECT_DOUBLE_EQ(late.max_ms, 40.0);
  const GapStats same = max_gap({kS, kS});
  EXPECT_EQ(same.intervals, 1u);
  EXPECT_DOUBLE_EQ(same.max_ms, 0.0);
}

TEST(RecorderGap, FoldsGapsOneByOneAndRefusesGarbage) {
  GapStats g;
  EXPECT_TRUE(g.add(12.0));
  EXPECT_TRUE(g.add(3.0));
  EXPECT_FALSE(g.add(-1.0));  // a wall clock stepped back
  EXPECT_FALSE(g.add(kNaN));
  EXPECT_FALSE(g.add(kInf));
  EXPECT_EQ(g.intervals, 2u);
  EXPECT_DOUBLE_EQ(g.max_ms, 12.0);
}

}  // namespace
}  // namespace edgefly::recorder
