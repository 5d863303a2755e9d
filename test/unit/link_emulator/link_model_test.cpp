// LinkModel, the emulated WiFi link behind the "over WiFi" results: delay and jitter statistics per
// distribution, independent and burst loss, scheduled outages, FIFO order and determinism for a
// seed, each over many seeded samples. The bounds are several standard errors of the estimate wide,
// so they hold for any seed, not only the one chosen.
#include "edgefly/link_emulator/link_model.hpp"

#include "edgefly/common/stats.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <vector>

namespace edgefly::link_emulator {
namespace {

constexpr TimeNs kMs = 1'000'000;
constexpr std::uint64_t kSeed = 42;

struct Flight {
  std::vector<std::optional<TimeNs>> deliveries;  // per sample, in arrival order
  std::vector<double> delay_ms;                   // of the delivered ones
  std::vector<TimeNs> arrivals;
  std::size_t lost = 0;
};

// n samples arriving every `spacing_ns`, starting at 1 s of monotonic time and emulator time 0.
Flight fly(const DirectionParams& p, std::size_t n, TimeNs spacing_ns = 10 * kMs, std::uint64_t seed = kSeed) {
  LinkModel link(p, seed);
  Flight r;
  for (std::size_t i = 0; i < n; ++i) {
    const TimeNs arrival = 1'000 * kMs + static_cast<TimeNs>(i) * spacing_ns;
    const auto at = link.schedule(arrival, ns_to_s(static_cast<TimeNs>(i) * spacing_ns));
    r.deliveries.push_back(at);
    r.arrivals.push_back(arrival);
    if (at) {
      r.delay_ms.push_back(ns_to_s(*at - arrival) * 1e3);
    } else {
      ++r.lost;
    }
  }
  EXPECT_EQ(link.lost(), r.lost);
  EXPECT_EQ(link.passed(), n - r.lost);
  return r;
}

double stddev(const std::vector<double>& v) {
  const double m = stats::summarize(v).mean;
  double s = 0.0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size() - 1));
}

DirectionParams jittery(const std::string& distribution, double delay_ms, double jitter_ms) {
  DirectionParams p;
  p.delay_ms = delay_ms;
  p.jitter_ms = jitter_ms;
  p.distribution = distribution;
  p.preserve_order = false;  // FIFO holds a sample behind earlier ones: the raw distribution is measured without it
  return p;
}

TEST(LinkModel, ConstantDelayIsExact) {
  DirectionParams p;
  p.delay_ms = 14.2;
  const Flight r = fly(p, 1000);
  EXPECT_EQ(r.lost, 0u);
  for (std::size_t i = 0; i < r.deliveries.size(); ++i)
    EXPECT_EQ(*r.deliveries[i] - r.arrivals[i], 14'200'000) << i;
  // "constant" ignores a jitter; a jitter of 0 makes any distribution constant.
  p.jitter_ms = 5.0;
  p.distribution = "constant";
  EXPECT_DOUBLE_EQ(stats::summarize(fly(p, 500).delay_ms).max, 14.2);
  p.distribution = "normal";
  p.jitter_ms = 0.0;
  EXPECT_DOUBLE_EQ(stats::summarize(fly(p, 500).delay_ms).min, 14.2);
}

TEST(LinkModel, NormalJitterHasTheConfiguredMeanAndSpread) {
  const Flight r = fly(jittery("normal", 30.0, 5.0), 100'000);
  const stats::Stats s = stats::summarize(r.delay_ms);
  ASSERT_EQ(s.count, 100'000u);
  EXPECT_NEAR(s.mean, 30.0, 0.1);       // standard error 5 / sqrt(1e5) = 0.016 ms
  EXPECT_NEAR(stddev(r.delay_ms), 5.0, 0.1);  // standard error ~ 5 / sqrt(2e5) = 0.011 ms
  EXPECT_NEAR(s.median, 30.0, 0.15);
  EXPECT_GT(s.p99, 30.0 + 2.2 * 5.0);   // the normal's p99 is mean + 2.33 sigma
  EXPECT_LT(s.p99, 30.0 + 2.45 * 5.0);
}

TEST(LinkModel, UniformJitterStaysWithinItsHalfWidth) {
  const Flight r = fly(jittery("uniform", 20.0, 4.0), 100'000);
  const stats::Stats s = stats::summarize(r.delay_ms);
  EXPECT_GE(s.min, 16.0);
  EXPECT_LE(s.max, 24.0);
  EXPECT_LT(s.min, 16.05);  // and fills it
  EXPECT_GT(s.max, 23.95);
  EXPECT_NEAR(s.mean, 20.0, 0.05);
  EXPECT_NEAR(stddev(r.delay_ms), 4.0 / std::sqrt(3.0), 0.05);
}

TEST(LinkModel, LognormalJitterHasTheConfiguredMeanAndSpreadOfTheDelayItself) {
  const Flight r = fly(jittery("lognormal", 20.0, 10.0), 200'000);
  const stats::Stats s = stats::summarize(r.delay_ms);
  EXPECT_GT(s.min, 0.0);
  EXPECT_NEAR(s.mean, 20.0, 0.2);  // standard error 10 / sqrt(2e5) = 0.022 ms
  EXPECT_NEAR(stddev(r.delay_ms), 10.0, 0.5);
  EXPECT_LT(s.median, s.mean);  // right-skewed: the median is below the mean
}

TEST(LinkModel, ADelayIsNeverNegative) {
  const Flight r = fly(jittery("normal", 1.0, 5.0), 20'000);  // most draws below 0 are clamped to 0
  const stats::Stats s = stats::summarize(r.delay_ms);
  EXPECT_GE(s.min, 0.0);
  EXPECT_DOUBLE_EQ(s.min, 0.0);  // positive control: the clamp was needed
}

TEST(LinkModel, IndependentLossHitsTheConfiguredFraction) {
  DirectionParams p;
  p.delay_ms = 5.0;
  p.loss_pct = 10.0;
  const Flight r = fly(p, 100'000);
  EXPECT_NEAR(static_cast<double>(r.lost) / 1e5, 0.10, 0.005);  // standard error 0.00095
  p.loss_pct = 0.0;
  EXPECT_EQ(fly(p, 10'000).lost, 0u);
  p.loss_pct = 100.0;
  EXPECT_EQ(fly(p, 10'000).lost, 10'000u);
}

// Mean length of the runs of consecutive losses.
double mean_loss_run(const Flight& r) {
  std::size_t runs = 0, lost = 0;
  bool in_run = false;
  for (const auto& d : r.deliveries) {
    if (!d) {
      ++lost;
      if (!in_run) ++runs;
    }
    in_run = !d;
  }
  return runs ? static_cast<double>(lost) / static_cast<double>(runs) : 0.0;
}

TEST(LinkModel, BurstLossFollowsTheGilbertElliottChain) {
  DirectionParams p;
  p.delay_ms = 5.0;
  p.burst_enter_pct = 1.0;
  p.burst_exit_pct = 20.0;
  const Flight r = fly(p, 400'000);
  // Stationary share of the burst state e / (e + x) = 1 / 21; bursts last 1 / x = 5 samples.
  EXPECT_NEAR(static_cast<double>(r.lost) / 4e5, 1.0 / 21.0, 0.005);
  EXPECT_NEAR(mean_loss_run(r), 5.0, 0.4);
  // Positive control: the same loss rate, independent, comes in runs of about one sample.
  DirectionParams indep;
  indep.delay_ms = 5.0;
  indep.loss_pct = 100.0 / 21.0;
  const Flight i = fly(indep, 400'000);
  EXPECT_NEAR(static_cast<double>(i.lost) / 4e5, 1.0 / 21.0, 0.005);
  EXPECT_LT(mean_loss_run(i), 1.2);
}

TEST(LinkModel, AScheduledOutageDropsExactlyItsWindow) {
  DirectionParams p;
  p.delay_ms = 5.0;
  p.outage_start_s = 1.0;
  p.outage_duration_s = 0.5;
  const Flight r = fly(p, 300, 10 * kMs);  // emulator time 0 .. 2.99 s
  for (std::size_t i = 0; i < r.deliveries.size(); ++i) {
    const bool in_window = i >= 100 && i < 150;  // [1.0 s, 1.5 s)
    EXPECT_EQ(!r.deliveries[i].has_value(), in_window) << "sample " << i << " at " << i * 10 << " ms";
  }
  EXPECT_EQ(r.lost, 50u);
}

TEST(LinkModel, PreserveOrderDeliversFirstInFirstOut) {
  DirectionParams p = jittery("normal", 20.0, 10.0);
  const Flight reordered = fly(p, 5000, 1 * kMs);  // 1 ms apart with 10 ms of jitter
  std::size_t overtaken = 0;
  for (std::size_t i = 1; i < reordered.deliveries.size(); ++i) overtaken += *reordered.deliveries[i] < *reordered.deliveries[i - 1];
  EXPECT_GT(overtaken, 100u) << "positive control: without FIFO this jitter reorders";
  p.preserve_order = true;
  const Flight fifo = fly(p, 5000, 1 * kMs);
  for (std::size_t i = 1; i < fifo.deliveries.size(); ++i) {
    ASSERT_GE(*fifo.deliveries[i], *fifo.deliveries[i - 1]) << "sample " << i << " overtook";
    ASSERT_GE(*fifo.deliveries[i], fifo.arrivals[i]) << "sample " << i << " before it arrived";
  }
}

TEST(LinkModel, ALostSampleDoesNotHoldBackTheNext) {
  DirectionParams p;
  p.delay_ms = 5.0;
  p.outage_start_s = 0.0;
  p.outage_duration_s = 0.05;  // the first 5 samples
  const Flight r = fly(p, 10, 10 * kMs);
  for (std::size_t i = 5; i < 10; ++i) EXPECT_EQ(*r.deliveries[i] - r.arrivals[i], 5 * kMs) << i;
}

TEST(LinkModel, TheSameSeedGivesTheSameLinkAndAnotherSeedAnother) {
  DirectionParams p = jittery("lognormal", 14.2, 6.0);
  p.loss_pct = 2.0;
  p.burst_enter_pct = 0.5;
  p.burst_exit_pct = 30.0;
  const Flight a = fly(p, 20'000, 10 * kMs, 7), b = fly(p, 20'000, 10 * kMs, 7), c = fly(p, 20'000, 10 * kMs, 8);
  EXPECT_EQ(a.deliveries, b.deliveries);
  EXPECT_NE(a.deliveries, c.deliveries);
  EXPECT_GT(a.lost, 0u);  // the loss draws are part of what must repeat
}

TEST(LinkModel, ParamsRefuseABurstThatNeverEnds) {
  DirectionParams p;
  params::Table t;
  p.bind(t, "uplink");
  EXPECT_TRUE(t.validate().empty());
  EXPECT_TRUE(t.set("uplink.burst_enter_pct=5").empty());
  EXPECT_TRUE(t.set("uplink.burst_exit_pct=0").empty());
  const auto errors = t.validate();
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_NE(errors[0].find("uplink.burst_exit_pct"), std::string::npos) << errors[0];
  DirectionParams q;
  params::Table u;
  q.bind(u, "downlink");
  EXPECT_TRUE(u.set("downlink.distribution=pareto").empty());  // a distribution the model does not have
  const auto choice = u.validate();
  ASSERT_EQ(choice.size(), 1u);
  EXPECT_NE(choice[0].find("downlink.distribution"), std::string::npos) << choice[0];
}

}  // namespace
}  // namespace edgefly::link_emulator
