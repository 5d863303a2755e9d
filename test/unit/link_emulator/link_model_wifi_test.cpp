// LinkModel, what WiFi has beyond a mean (the realistic profile): heavy-tailed delay spikes (a
// truncated Pareto), random short outages shared by both directions (a renewal process), and the
// head-of-line blocking a spike causes in FIFO order. Statistics over many seeded samples, with
// bounds several standard errors wide; each check has its positive control beside it.
#include "edgefly/link_emulator/link_model.hpp"

#include "edgefly/common/stats.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <vector>

namespace edgefly::link_emulator {
namespace {

constexpr TimeNs kMs = 1'000'000;

DirectionParams spiky(double tail_pct, double scale_ms, double shape, double max_ms) {
  DirectionParams p;
  p.delay_ms = 10.0;
  p.distribution = "constant";
  p.tail_pct = tail_pct;
  p.tail_scale_ms = scale_ms;
  p.tail_shape = shape;
  p.tail_max_ms = max_ms;
  p.preserve_order = false;  // the raw spike distribution, without FIFO hold-back
  return p;
}

// Extra delay beyond the constant 10 ms of every delivered sample, n samples 10 ms apart.
std::vector<double> extra_ms(LinkModel& link, std::size_t n) {
  std::vector<double> out;
  for (std::size_t i = 0; i < n; ++i) {
    const TimeNs arrival = 1'000 * kMs + static_cast<TimeNs>(i) * 10 * kMs;
    if (const auto at = link.schedule(arrival, ns_to_s(static_cast<TimeNs>(i) * 10 * kMs)))
      out.push_back(ns_to_s(*at - arrival) * 1e3 - 10.0);
  }
  return out;
}

double share_above(const std::vector<double>& v, double x) {
  std::size_t n = 0;
  for (double d : v) n += d > x;
  return static_cast<double>(n) / static_cast<double>(v.size());
}

TEST(LinkModelWifi, DelaySpikesHitTheirShareWithAParetoTail) {
  LinkModel link(spiky(5.0, 5.0, 1.5, 1000.0), 11);
  const std::vector<double> extra = extra_ms(link, 400'000);
  ASSERT_EQ(extra.size(), 400'000u);
  std::vector<double> spikes;
  for (double d : extra)
    if (d > 1e-6) spikes.push_back(d);
  EXPECT_EQ(spikes.size(), link.spikes());
  // 5 % of the samples (standard error 0.034 %).
  EXPECT_NEAR(static_cast<double>(spikes.size()) / 4e5, 0.05, 0.002);
  const stats::Stats s = stats::summarize(spikes);
  EXPECT_GE(s.min, 5.0);  // nothing below the scale x_m
  // Survival (x_m / x)^alpha: 0.354 at 2 x_m, 0.0442 at 8 x_m, 0.0028 at 50 x_m (about 20 000 spikes).
  EXPECT_NEAR(share_above(spikes, 10.0), std::pow(0.5, 1.5), 0.015);
  EXPECT_NEAR(share_above(spikes, 40.0), std::pow(1.0 / 8.0, 1.5), 0.006);
  EXPECT_NEAR(share_above(spikes, 250.0), std::pow(1.0 / 50.0, 1.5), 0.0015);
  // Heavy: the largest of 20 000 spikes is far beyond a light tail's (an exponential of the same
  // mean, 15 ms, would reach about 15 ln(20000) = 150 ms).
  EXPECT_GT(s.max, 300.0);
  EXPECT_LE(s.max, 1000.0);
  // Positive control: without the tail, every sample gets exactly the base delay.
  LinkModel plain(spiky(0.0, 5.0, 1.5, 1000.0), 11);
  const stats::Stats none = stats::summarize(extra_ms(plain, 10'000));
  EXPECT_NEAR(none.max, 0.0, 1e-6);
  EXPECT_EQ(plain.spikes(), 0u);
}

TEST(LinkModelWifi, SpikesAreTruncatedAtTheirMaximum) {
  LinkModel link(spiky(10.0, 5.0, 1.5, 50.0), 12);
  std::vector<double> spikes;
  for (double d : extra_ms(link, 200'000))
    if (d > 1e-6) spikes.push_back(d);
  const stats::Stats s = stats::summarize(spikes);
  EXPECT_LE(s.max, 50.0 + 1e-6);
  // The mass beyond the cap lands on it: (5 / 50)^1.5 = 3.16 % of the spikes (about 20 000).
  std::size_t at_cap = 0;
  for (double d : spikes) at_cap += d > 50.0 - 1e-6;
  EXPECT_NEAR(static_cast<double>(at_cap) / static_cast<double>(spikes.size()), std::pow(0.1, 1.5), 0.004);
}

TEST(LinkModelWifi, ASpikeHoldsTheSamplesBehindItInFifoOrder) {
  DirectionParams p = spiky(2.0, 30.0, 1.5, 200.0);  // spikes of 30 ms and more, samples 10 ms apart
  p.preserve_order = true;
  LinkModel link(p, 13);
  std::vector<std::optional<TimeNs>> at;
  std::vector<TimeNs> arrival;
  for (int i = 0; i < 20'000; ++i) {
    arrival.push_back(static_cast<TimeNs>(i) * 10 * kMs);
    at.push_back(link.schedule(arrival.back(), ns_to_s(arrival.back())));
  }
  std::size_t held = 0;
  for (std::size_t i = 1; i < at.size(); ++i) {
    ASSERT_GE(*at[i], *at[i - 1]);
    // A sample that arrived after a spiked one leaves with it, later than its own 10 ms.
    if (*at[i] - arrival[i] > 10 * kMs && *at[i] == *at[i - 1]) ++held;
  }
  EXPECT_GT(link.spikes(), 300u);
  EXPECT_GT(held, link.spikes()) << "a spike of >= 30 ms holds at least the next 2 samples";
  // Positive control: without FIFO the samples behind a spike leave on time.
  p.preserve_order = false;
  LinkModel free(p, 13);
  std::size_t late_neighbours = 0;
  std::optional<TimeNs> prev;
  for (int i = 0; i < 20'000; ++i) {
    const TimeNs a = static_cast<TimeNs>(i) * 10 * kMs;
    const auto d = free.schedule(a, ns_to_s(a));
    if (prev && *d == *prev) ++late_neighbours;
    prev = d;
  }
  EXPECT_EQ(late_neighbours, 0u);
}

// Scans an outage process every step_ms for span_s; returns the outage windows seen [start, end).
std::vector<std::pair<double, double>> scan(OutageProcess& o, double span_s, double step_ms) {
  std::vector<std::pair<double, double>> windows;
  bool down = false;
  const auto steps = static_cast<long>(span_s * 1e3 / step_ms);
  for (long i = 0; i <= steps; ++i) {
    const double t = static_cast<double>(i) * step_ms * 1e-3;
    const bool now = o.in_outage(t);
    if (now && !down) windows.emplace_back(t, t);
    if (now) windows.back().second = t + step_ms * 1e-3;
    down = now;
  }
  return windows;
}

TEST(LinkModelWifi, RandomOutagesHaveTheConfiguredRateDurationAndShareOfTime) {
  OutageParams p;
  p.per_min = 6.0;  // mean up-time 10 s
  p.min_s = 0.1;
  p.max_s = 0.5;    // mean outage 0.3 s
  OutageProcess o(p, 21);
  const double span_s = 6000.0;
  const auto windows = scan(o, span_s, 1.0);
  // About 6000 / 10.3 = 583 outages; the count of a renewal process has a standard error ~ sqrt(583) = 24.
  EXPECT_NEAR(static_cast<double>(windows.size()), span_s / 10.3, 100.0);
  EXPECT_EQ(o.started(), windows.size());
  double down_s = 0.0;
  std::vector<double> durations;
  for (const auto& [a, b] : windows) {
    durations.push_back(b - a);
    down_s += b - a;
  }
  const stats::Stats d = stats::summarize(durations);
  EXPECT_GE(d.min, 0.1 - 0.0011);
  EXPECT_LE(d.max, 0.5 + 0.0011);
  EXPECT_NEAR(d.mean, 0.3, 0.02);  // uniform: std 0.115 s, standard error 0.005 s
  // Share of time down E[D] / (E[up] + E[D]) = 0.3 / 10.3 = 2.9 %.
  EXPECT_NEAR(down_s / span_s, 0.3 / 10.3, 0.005);
}

TEST(LinkModelWifi, TheOutageTimelineDependsOnTheSeedNotOnWhenItIsAsked) {
  OutageParams p;
  p.per_min = 30.0;
  p.min_s = 0.05;
  p.max_s = 0.3;
  OutageProcess fine(p, 5), coarse(p, 5), other(p, 6);
  std::size_t agree = 0, differ_from_other = 0, down = 0;
  for (long i = 0; i < 600'000; ++i) {  // 600 s at 1 ms; the coarse one asked every 7 ms only
    const double t = static_cast<double>(i) * 1e-3;
    const bool f = fine.in_outage(t);
    const bool x = other.in_outage(t);
    down += f;
    differ_from_other += f != x;
    if (i % 7 == 0) {
      ASSERT_EQ(coarse.in_outage(t), f) << "at " << t << " s";
      ++agree;
    }
  }
  EXPECT_GT(down, 10'000u) << "positive control: there were outages to agree on";
  EXPECT_GT(differ_from_other, 5'000u) << "another seed gives another timeline";
  EXPECT_EQ(coarse.started(), fine.started());  // windows no coarse query fell into still count
  EXPECT_GT(agree, 80'000u);
}

TEST(LinkModelWifi, BothDirectionsLoseTheSameOutagesButDrawTheirOwnJitter) {
  DirectionParams p;
  p.delay_ms = 15.0;
  p.jitter_ms = 3.0;
  p.distribution = "lognormal";
  OutageParams o;
  o.per_min = 20.0;
  o.min_s = 0.05;
  o.max_s = 0.3;
  LinkModel up(p, 1, o, 99), down(p, 2, o, 99), elsewhere(p, 2, o, 100);
  std::size_t both_lost = 0, delays_differ = 0, lost_differ = 0;
  for (int i = 0; i < 60'000; ++i) {  // 10 min of 100 Hz samples
    const TimeNs a = static_cast<TimeNs>(i) * 10 * kMs;
    const auto u = up.schedule(a, ns_to_s(a));
    const auto d = down.schedule(a, ns_to_s(a));
    const auto e = elsewhere.schedule(a, ns_to_s(a));
    ASSERT_EQ(u.has_value(), d.has_value()) << "sample " << i << ": an outage cuts both directions";
    if (!u) ++both_lost;
    if (u && d && *u != *d) ++delays_differ;
    lost_differ += d.has_value() != e.has_value();
  }
  EXPECT_EQ(up.lost(), up.lost_in_outage());  // no other loss configured
  EXPECT_EQ(up.lost_in_outage(), both_lost);
  EXPECT_GT(both_lost, 500u);                 // 20 per min of ~0.175 s: ~5.5 % of 60 000
  EXPECT_GT(up.outages_started(), 150u);
  EXPECT_GT(delays_differ, 50'000u) << "the directions' jitter is independent";
  EXPECT_GT(lost_differ, 500u) << "positive control: another outage seed loses other samples";
}

TEST(LinkModelWifi, ParamsRefuseATruncationBelowTheScaleAndInvertedOutageBounds) {
  DirectionParams p;
  OutageParams o;
  params::Table t;
  p.bind(t, "uplink");
  o.bind(t, "outages");
  EXPECT_TRUE(t.validate().empty());
  EXPECT_TRUE(t.set("uplink.tail_pct=2").empty());
  EXPECT_TRUE(t.set("uplink.tail_scale_ms=20").empty());
  EXPECT_TRUE(t.set("uplink.tail_max_ms=10").empty());
  EXPECT_TRUE(t.set("outages.min_s=0.5").empty());
  EXPECT_TRUE(t.set("outages.max_s=0.2").empty());
  const auto errors = t.validate();
  ASSERT_EQ(errors.size(), 2u);
  EXPECT_NE(errors[0].find("uplink.tail_max_ms"), std::string::npos) << errors[0];
  EXPECT_NE(errors[1].find("outages.max_s"), std::string::npos) << errors[1];
  // A shape of 1 or less has no finite mean: refused by the range.
  DirectionParams q;
  params::Table u;
  q.bind(u, "downlink");
  EXPECT_TRUE(u.set("downlink.tail_shape=1.0").empty());
  const auto range = u.validate();
  ASSERT_EQ(range.size(), 1u);
  EXPECT_NE(range[0].find("downlink.tail_shape"), std::string::npos) << range[0];
}

}  // namespace
}  // namespace edgefly::link_emulator
