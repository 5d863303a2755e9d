// stats::summarize and percentile: the statistics behind every table and every verdict. An empty
// set has no statistic (NaN, count 0), never 0; NaN/Inf inputs are skipped and counted.
#include "edgefly/common/stats.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <vector>

namespace edgefly::stats {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

void expect_no_figures(const Stats& s) {
  EXPECT_TRUE(std::isnan(s.mean));
  EXPECT_TRUE(std::isnan(s.median));
  EXPECT_TRUE(std::isnan(s.p99));
  EXPECT_TRUE(std::isnan(s.max));
  EXPECT_TRUE(std::isnan(s.min));
  EXPECT_TRUE(std::isnan(s.rms));
}

TEST(CommonStats, AnEmptySetHasNoStatisticNotZero) {
  const Stats s = summarize({});
  EXPECT_EQ(s.count, 0u);
  EXPECT_EQ(s.nonfinite, 0u);
  expect_no_figures(s);
  for (double q : {0.0, 0.5, 0.99, 1.0}) EXPECT_TRUE(std::isnan(percentile({}, q))) << "q " << q;
  // A default Stats (what a writer holds before it has summarized anything) is just as empty.
  expect_no_figures(Stats{});
}

TEST(CommonStats, OneValueIsEveryFigure) {
  const Stats s = summarize({-2.5});
  EXPECT_EQ(s.count, 1u);
  EXPECT_DOUBLE_EQ(s.mean, -2.5);
  EXPECT_DOUBLE_EQ(s.median, -2.5);
  EXPECT_DOUBLE_EQ(s.p99, -2.5);
  EXPECT_DOUBLE_EQ(s.min, -2.5);
  EXPECT_DOUBLE_EQ(s.max, -2.5);
  EXPECT_DOUBLE_EQ(s.rms, 2.5);
  for (double q : {0.0, 0.3, 1.0}) EXPECT_DOUBLE_EQ(percentile({-2.5}, q), -2.5);
}

TEST(CommonStats, TwoValuesInterpolateBetweenRanks) {
  const Stats s = summarize({3.0, 1.0});
  EXPECT_EQ(s.count, 2u);
  EXPECT_DOUBLE_EQ(s.mean, 2.0);
  EXPECT_DOUBLE_EQ(s.median, 2.0);
  EXPECT_DOUBLE_EQ(s.p99, 1.0 + 0.99 * 2.0);
  EXPECT_DOUBLE_EQ(s.min, 1.0);
  EXPECT_DOUBLE_EQ(s.max, 3.0);
  EXPECT_DOUBLE_EQ(s.rms, std::sqrt(5.0));
  EXPECT_DOUBLE_EQ(percentile({3.0, 1.0}, 0.25), 1.5);
}

TEST(CommonStats, KnownQuantilesOfAShuffledRange) {
  std::vector<double> v;
  for (int i = 0; i <= 100; ++i) v.push_back(i);
  std::mt19937 rng(7);
  std::shuffle(v.begin(), v.end(), rng);
  for (int k = 0; k <= 100; k += 5) EXPECT_DOUBLE_EQ(percentile(v, k / 100.0), k) << "q " << k / 100.0;
  const Stats s = summarize(v);
  EXPECT_EQ(s.count, 101u);
  EXPECT_DOUBLE_EQ(s.median, 50.0);
  EXPECT_DOUBLE_EQ(s.p99, 99.0);
  EXPECT_DOUBLE_EQ(s.min, 0.0);
  EXPECT_DOUBLE_EQ(s.max, 100.0);
  EXPECT_DOUBLE_EQ(s.mean, 50.0);
  EXPECT_NEAR(s.rms, std::sqrt(338350.0 / 101.0), 1e-12);  // sum of k^2, k = 0..100
  // Ten values: ranks 0..9, so q = 0.25 sits a quarter of the way from the 3rd to the 4th value.
  EXPECT_DOUBLE_EQ(percentile({10, 1, 9, 2, 8, 3, 7, 4, 6, 5}, 0.25), 3.25);
  EXPECT_DOUBLE_EQ(percentile({10, 1, 9, 2, 8, 3, 7, 4, 6, 5}, 0.99), 9.91);
}

TEST(CommonStats, NaNAndInfInputsAreSkippedAndCounted) {
  const Stats s = summarize({1.0, kNaN, 3.0, kInf, -kInf});
  EXPECT_EQ(s.count, 2u);
  EXPECT_EQ(s.nonfinite, 3u);
  EXPECT_DOUBLE_EQ(s.mean, 2.0);
  EXPECT_DOUBLE_EQ(s.median, 2.0);
  EXPECT_DOUBLE_EQ(s.min, 1.0);
  EXPECT_DOUBLE_EQ(s.max, 3.0);
  EXPECT_DOUBLE_EQ(s.rms, std::sqrt(5.0));
  // A NaN first (where a running max would have started from it) changes nothing either.
  EXPECT_DOUBLE_EQ(summarize({kNaN, 5.0, 1.0}).max, 5.0);
  EXPECT_DOUBLE_EQ(percentile({kNaN, 5.0, 1.0, kNaN}, 1.0), 5.0);
  EXPECT_DOUBLE_EQ(percentile({kNaN, 5.0, 1.0, kNaN}, 0.0), 1.0);
  // Nothing finite: as empty as no input at all, with the skipped inputs counted.
  const Stats none = summarize({kNaN, kInf, kNaN});
  EXPECT_EQ(none.count, 0u);
  EXPECT_EQ(none.nonfinite, 3u);
  expect_no_figures(none);
  EXPECT_TRUE(std::isnan(percentile({kNaN, -kInf}, 0.5)));
}

TEST(CommonStats, PercentileRefusesAQuantileOutsideZeroToOne) {
  for (double q : {-0.01, 1.01, 99.0, kNaN}) EXPECT_THROW(percentile({1.0, 2.0}, q), std::invalid_argument) << q;
  EXPECT_THROW(percentile({}, 2.0), std::invalid_argument);  // even with nothing to sort
}

TEST(CommonStats, OrderOfTheInputDoesNotMatter) {
  std::vector<double> v{0.3, 7.1, -2.0, 4.4, 4.4, 1e-3, 12.5, 0.0};
  const Stats a = summarize(v);
  std::reverse(v.begin(), v.end());
  const Stats b = summarize(v);
  EXPECT_DOUBLE_EQ(a.median, b.median);
  EXPECT_DOUBLE_EQ(a.p99, b.p99);
  EXPECT_NEAR(a.mean, b.mean, 1e-12);
  EXPECT_DOUBLE_EQ(a.max, 12.5);
  EXPECT_DOUBLE_EQ(a.min, -2.0);
}

TEST(CommonStats, PercentileInPlaceIsTheSamePercentileOverAFixedBuffer) {
  // The allocation-free form (the RTT filter's): same figures, NaN over nothing finite.
  std::array<double, 6> buf{7.0, kNaN, 1.0, 4.0, kInf, 2.0};
  EXPECT_DOUBLE_EQ(percentile_in_place(buf.data(), buf.data() + buf.size(), 0.5),
                   percentile({7.0, kNaN, 1.0, 4.0, kInf, 2.0}, 0.5));
  std::array<double, 4> even{4.0, 1.0, 3.0, 2.0};
  EXPECT_DOUBLE_EQ(percentile_in_place(even.data(), even.data() + even.size(), 0.5), 2.5);
  std::array<double, 2> none{kNaN, kInf};
  EXPECT_TRUE(std::isnan(percentile_in_place(none.data(), none.data() + none.size(), 0.5)));
  EXPECT_TRUE(std::isnan(percentile_in_place(none.data(), none.data(), 0.5)));  // an empty range
  EXPECT_THROW(percentile_in_place(even.data(), even.data() + even.size(), 1.5), std::invalid_argument);
}

}  // namespace
}  // namespace edgefly::stats
