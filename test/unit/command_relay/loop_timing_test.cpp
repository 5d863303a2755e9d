// The Eq. 3 timing chain: exact split on one host, NTP-style offset estimate otherwise, host ids.
#include "relay_test_support.hpp"

#include "edgefly/command_relay/host_id.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace edgefly::relay {
namespace {

using test::kMs;
constexpr TimeNs kUs = 1000;

// A command whose odometry left the robot at t1 (robot clock), with the given travel and exec times,
// on an edge whose clock reads robot + offset. Returns the command and its robot arrival time.
std::pair<MpcCommand, TimeNs> exchange(std::uint64_t seq, TimeNs t1, TimeNs up_ns, TimeNs exec_ns, TimeNs down_ns,
                                       TimeNs offset_ns, std::uint64_t host) {
  MpcCommand c = test::nominal_command("mpc-a", seq, t1);
  c.edge_host_id = host;
  c.odom_receive_ns = t1 + up_ns + offset_ns;
  c.solve_start_ns = c.odom_receive_ns + kMs;
  c.solve_end_ns = c.solve_start_ns + exec_ns / 2;
  c.send_ns = c.odom_receive_ns + exec_ns;
  return {c, t1 + up_ns + exec_ns + down_ns};
}

TEST(CommandRelayTiming, SameHostSplitIsExact) {
  LoopTimingEstimator est(42, 10);
  const auto [c, t4] = exchange(1, 1'000 * kMs, 14'200 * kUs, 16'100 * kUs, 17'600 * kUs, 0, 42);
  const LoopTimingSample s = est.on_command(c, t4);
  EXPECT_TRUE(s.offset_exact);
  EXPECT_EQ(s.clock_offset_ms, 0.0);
  EXPECT_NEAR(s.t_ttre_ms, 14.2, 1e-9);  // the paper's helix means
  EXPECT_NEAR(s.t_exec_ms, 16.1, 1e-9);
  EXPECT_NEAR(s.t_tter_ms, 17.6, 1e-9);
  EXPECT_NEAR(s.rtt_ms, 47.9, 1e-9);
  EXPECT_NEAR(s.solve_ms, 8.05, 1e-9);
  EXPECT_EQ(s.controller_id, "mpc-a");
  EXPECT_EQ(s.seq, 1u);
}

TEST(CommandRelayTiming, DeclaredSynchronizedClocksSplitExactlyAcrossHosts) {
  // timing.clocks synchronized (chrony/PTP): another host, yet the one-way times are measured directly,
  // the asymmetric 14.2 / 17.6 ms included. The same exchange with independent clocks is estimated
  // (the control: half the asymmetry lands on each leg).
  LoopTimingEstimator declared(42, 10, true), independent(42, 10);
  const auto [c, t4] = exchange(1, 1'000 * kMs, 14'200 * kUs, 16'100 * kUs, 17'600 * kUs, 0, 7);
  const LoopTimingSample s = declared.on_command(c, t4);
  EXPECT_TRUE(s.offset_exact);
  EXPECT_EQ(s.clock_offset_ms, 0.0);
  EXPECT_NEAR(s.t_ttre_ms, 14.2, 1e-9);
  EXPECT_NEAR(s.t_tter_ms, 17.6, 1e-9);
  const LoopTimingSample e = independent.on_command(c, t4);
  EXPECT_FALSE(e.offset_exact);
  EXPECT_NEAR(e.t_ttre_ms, 15.9, 1e-9);  // (14.2 + 17.6) / 2: the symmetric-link estimate
  EXPECT_NEAR(e.t_tter_ms, 15.9, 1e-9);
}

TEST(CommandRelayTiming, TracksAnHourOffsetDriftingAt200Ppm) {
  // The robot clock an hour behind and 200 ppm fast (the clock-offset system test's case): with a
  // 100-sample (1 s) window the estimate follows the drift within 1 ms at every sample.
  LoopTimingEstimator est(1, 100);
  std::mt19937 rng(5);
  std::uniform_int_distribution<TimeNs> jitter(0, 300 * kUs);
  for (int i = 0; i < 3000; ++i) {  // 30 s at 100 Hz
    const TimeNs real_t1 = 1'700'000'000'000'000'000 + i * 10 * kMs;
    const double elapsed_s = i * 0.01;
    // edge minus robot = -(offset + drift * elapsed)
    const TimeNs offset = 3'600'000 * kMs - static_cast<TimeNs>(std::llround(200e-6 * elapsed_s * 1e9));
    const auto [c, t4] = exchange(static_cast<std::uint64_t>(i + 1), real_t1 - offset, 250 * kUs + jitter(rng),
                                  120 * kUs, 250 * kUs + jitter(rng), offset, 2);
    const LoopTimingSample s = est.on_command(c, t4);
    ASSERT_NEAR(s.clock_offset_ms, ns_to_s(offset) * 1e3, 1.0) << i;
  }
}

TEST(CommandRelayTiming, HostIdZeroNeverCountsAsSameHost) {
  LoopTimingEstimator est(0, 10);
  const auto [c, t4] = exchange(1, kMs, kMs, kMs, kMs, 0, 0);
  EXPECT_FALSE(est.on_command(c, t4).offset_exact);
}

TEST(CommandRelayTiming, NtpRecoversAKnownOffsetWithSymmetricDelays) {
  // Edge clock 1.7e18 ns ahead (realtime vs. a sim clock) plus 3.21 ms; each exchange symmetric.
  const TimeNs offset = 1'700'000'000'000'000'000 + 3'210 * kUs;
  LoopTimingEstimator est(1, 50);
  std::mt19937 rng(11);
  std::uniform_int_distribution<TimeNs> travel(5 * kMs, 30 * kMs), exec(5 * kMs, 20 * kMs);
  for (int i = 0; i < 200; ++i) {
    const TimeNs d = travel(rng);
    const auto [c, t4] = exchange(static_cast<std::uint64_t>(i + 1), (1000 + 10 * i) * kMs, d, exec(rng), d, offset, 2);
    const LoopTimingSample s = est.on_command(c, t4);
    EXPECT_FALSE(s.offset_exact);
    EXPECT_NEAR(s.clock_offset_ms, ns_to_s(offset) * 1e3, 1e-3);
    EXPECT_NEAR(s.t_ttre_ms, ns_to_s(d) * 1e3, 1e-6) << "split exact when the one-way delays are equal";
    EXPECT_NEAR(s.t_ttre_ms + s.t_exec_ms + s.t_tter_ms, s.rtt_ms, 1e-6) << "Eq. 3";
  }
}

TEST(CommandRelayTiming, MinimumDelayFilterRejectsJitter) {
  // Independent jitter on each leg: the least-delayed exchange in the window has the least asymmetry.
  const TimeNs offset = -250 * kMs;
  LoopTimingEstimator est(1, 100);
  std::mt19937 rng(5);
  std::exponential_distribution<double> jitter(1.0 / 8e6);  // mean 8 ms queueing per leg
  LoopTimingSample last;
  for (int i = 0; i < 300; ++i) {
    const auto up = 4 * kMs + static_cast<TimeNs>(jitter(rng)), down = 4 * kMs + static_cast<TimeNs>(jitter(rng));
    const auto [c, t4] = exchange(static_cast<std::uint64_t>(i + 1), (1000 + 10 * i) * kMs, up, 10 * kMs, down, offset, 2);
    last = est.on_command(c, t4);
  }
  EXPECT_NEAR(last.clock_offset_ms, -250.0, 1.0) << "single exchanges err by up to ~10 ms here";
}

TEST(CommandRelayTiming, AsymmetricDelaysBiasTheSplitByHalfTheDifference) {
  // 20 ms up, 5 ms down: NTP assumes symmetry, so the offset is off by (20 - 5) / 2 = 7.5 ms and both
  // legs read 12.5 ms. RTT and T_exec stay exact.
  const TimeNs offset = 40 * kMs;
  LoopTimingEstimator est(1, 20);
  LoopTimingSample s;
  for (int i = 0; i < 30; ++i) {
    const auto [c, t4] = exchange(static_cast<std::uint64_t>(i + 1), (1000 + 10 * i) * kMs, 20 * kMs, 12 * kMs, 5 * kMs,
                                  offset, 2);
    s = est.on_command(c, t4);
  }
  EXPECT_NEAR(s.clock_offset_ms, 40.0 + 7.5, 1e-9);
  EXPECT_NEAR(s.t_ttre_ms, 12.5, 1e-9);
  EXPECT_NEAR(s.t_tter_ms, 12.5, 1e-9);
  EXPECT_NEAR(s.rtt_ms, 37.0, 1e-9);
  EXPECT_NEAR(s.t_exec_ms, 12.0, 1e-9);
}

TEST(CommandRelayTiming, WindowForgetsAnOldClockAndHostsAreSeparate) {
  LoopTimingEstimator est(1, 10);
  // A very fast exchange under offset 0, then the edge clock steps by +100 ms.
  auto [c0, t0] = exchange(1, 1000 * kMs, kMs, 5 * kMs, kMs, 0, 2);
  est.on_command(c0, t0);
  LoopTimingSample s;
  for (int i = 0; i < 10; ++i) {
    auto [c, t4] = exchange(static_cast<std::uint64_t>(i + 2), (1100 + 10 * i) * kMs, 10 * kMs, 5 * kMs, 10 * kMs,
                            100 * kMs, 2);
    s = est.on_command(c, t4);
    if (i < 9) {
      EXPECT_NEAR(s.clock_offset_ms, 0.0, 1e-9) << "fast old exchange still in the window";
    }
  }
  EXPECT_NEAR(s.clock_offset_ms, 100.0, 1e-9) << "pushed out after 10 samples";
  auto [c3, t3] = exchange(50, 2000 * kMs, 10 * kMs, 5 * kMs, 10 * kMs, -30 * kMs, 3);
  EXPECT_NEAR(est.on_command(c3, t3).clock_offset_ms, -30.0, 1e-9) << "host 3 has its own clock";
}

TEST(CommandRelayTiming, RelayReportsTimingOfAcceptedCommandsOnly) {
  Relay relay(test::test_params(), test::kHost);
  MpcCommand c = test::nominal_command("mpc-a", 1, 1000 * kMs);
  const CommandResult ok = relay.on_command(c, 1030 * kMs);
  ASSERT_TRUE(ok.timed);
  EXPECT_TRUE(ok.timing.offset_exact);
  EXPECT_NEAR(ok.timing.rtt_ms, 30.0, 1e-9);
  EXPECT_NEAR(ok.timing.t_ttre_ms, 10.0, 1e-9);
  EXPECT_NEAR(ok.timing.t_exec_ms, 6.0, 1e-9);
  EXPECT_NEAR(ok.timing.t_tter_ms, 14.0, 1e-9);
  EXPECT_NEAR(relay.last_command_rtt_ms(), 30.0, 1e-9);
  EXPECT_FALSE(relay.on_command(c, 1031 * kMs).timed) << "duplicate";
}

TEST(CommandRelayHostId, Fnv1a64KnownVectorsAndBootId) {
  EXPECT_EQ(fnv1a64(""), 0xcbf29ce484222325ULL);
  EXPECT_EQ(fnv1a64("a"), 0xaf63dc4c8601ec8cULL);
  EXPECT_EQ(fnv1a64("foobar"), 0x85944171f73967e8ULL);
  const std::uint64_t id = local_host_id();
  EXPECT_NE(id, 0u) << "/proc/sys/kernel/random/boot_id readable on Linux";
  EXPECT_EQ(id, local_host_id());
}

}  // namespace
}  // namespace edgefly::relay
