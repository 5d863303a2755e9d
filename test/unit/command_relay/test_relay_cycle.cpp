// RelayCycle, the per-cycle path of edgefly-command-relay and of every vehicle of edgefly-fleet-sim:
// the command message converted into a reused struct, judged and played, the attitude, status and
// loop-timing messages filled - with no allocation per cycle once warm, through operator new or
// Eigen's heap (alloc_check.hpp: this binary recompiles the libraries under test to see the latter).
#include "alloc_check.hpp"

#include <edgefly/command_relay/relay_cycle.hpp>
#include <edgefly/common/convert.hpp>

#include <gtest/gtest.h>

#include <cmath>

namespace edgefly::relay {
namespace {

constexpr TimeNs kMs = 1'000'000;
constexpr TimeNs kT0 = 1'700'000'000'000'000'000LL;
constexpr std::uint64_t kRobotHost = 42, kEdgeHost = 43;  // two hosts: the offset is estimated

/// The MPC's message for time t_ns: odometry 2 ms old, plan starting 1 ms ago, hover.
edgefly::msg::MpcCommand command_msg(std::uint64_t seq, TimeNs t_ns, const std::string& id) {
  MpcCommand c;
  c.controller_id = id;
  c.seq = seq;
  c.edge_host_id = kEdgeHost;
  c.odom_stamp_ns = t_ns - 2 * kMs;
  c.odom_receive_ns = t_ns - 2 * kMs + 300'000;
  c.solve_start_ns = c.odom_receive_ns + 10'000;
  c.solve_end_ns = c.solve_start_ns + 100'000;
  c.send_ns = c.solve_end_ns + 10'000;
  c.plan_start_ns = t_ns - kMs;
  c.dt_s = 0.01;
  c.plan.assign(100, PlanStep{kGravity_mps2, 0.01, -0.01, 0.0});
  c.status = 0;
  c.iterations = 2;
  c.cost = 1.0;
  edgefly::msg::MpcCommand m;
  convert::to_msg(c, m);
  return m;
}

TEST(RelayCycle, PlaysTheCommandAndReportsItsStatusAndTiming) {
  RelayCycle cycle(Params{}, kRobotHost);
  const TimeNs t = kT0;
  const CommandResult& r = cycle.on_command(command_msg(1, t, "mpc-a"), t);
  ASSERT_TRUE(r.verdict.accepted()) << r.verdict.detail;
  ASSERT_TRUE(r.timed);
  EXPECT_EQ(cycle.timing_msg().controller_id(), "mpc-a");
  EXPECT_NEAR(cycle.timing_msg().rtt_ms(), 2.0, 1e-9);
  EXPECT_EQ(convert::from_msg_time(cycle.timing_msg().header().stamp()), t);
  cycle.tick(t);
  EXPECT_EQ(cycle.relay().state(), RelayState::kNominal);
  EXPECT_NEAR(cycle.attitude_msg().roll(), 0.0, 0.011);  // rate limited from level towards 0.01
  const edgefly::msg::RelayStatus& s = cycle.status(t);
  EXPECT_EQ(s.state(), edgefly::msg::RelayStatus_Constants::STATE_NOMINAL);
  EXPECT_EQ(s.active_controller(), "mpc-a");
  EXPECT_EQ(s.accepted(), 1u);
  EXPECT_NEAR(s.last_command_rtt_ms(), 2.0, 1e-9);  // the RTT, as the field now says
  // A duplicate: rejected for order, counted in the status, not timed.
  const CommandResult& dup = cycle.on_command(command_msg(1, t + kMs, "mpc-a"), t + kMs);
  EXPECT_FALSE(dup.verdict.accepted());
  EXPECT_FALSE(dup.timed);
  EXPECT_EQ(cycle.status(t + kMs).rejected_order(), 1u);
}

TEST(RelayCycleNoAlloc, OneCycleAllocatesNothingOnceWarm) {
  RelayCycle cycle(Params{}, kRobotHost);
  const std::string id = "mpc-replica-with-a-long-name";  // longer than the short-string buffer
  nav_msgs::msg::Odometry odom_msg;
  trajectory_msgs::msg::MultiDOFJointTrajectory ref_msg;
  ReferencePreview preview;  // the node's reused scratch
  preview.samples.reserve(256);
  {
    ReferencePreview p;
    p.stamp_ns = kT0;
    p.samples.assign(150, ReferenceSample{});
    for (std::size_t i = 0; i < p.samples.size(); ++i) p.samples[i].t_ns = kT0 + static_cast<TimeNs>(i) * 10 * kMs;
    convert::to_msg(p, "world", ref_msg);
  }
  long operator_new = 0, eigen = 0, accepted = 0;
  for (int i = 0; i < 300; ++i) {
    const TimeNs t = kT0 + i * 10 * kMs;
    const edgefly::msg::MpcCommand m = command_msg(static_cast<std::uint64_t>(i + 1), t, id);  // the MPC's side
    OdometrySample o;
    o.stamp_ns = t - kMs;
    o.p_W = {0.0, 0.0, 2.0};
    convert::to_msg(o, "world", "uav1/base_link", odom_msg);
    {
      test::AllocationScope scope;
      // The relay node's callbacks and tick, in the order they run.
      OdometrySample s;
      if (convert::from_msg(odom_msg, s)) cycle.relay().on_odometry(s, t);
      if (convert::from_msg(ref_msg, preview))
        cycle.relay().on_reference_point(preview.samples.front().p_W, preview.samples.front().yaw_rad);
      const CommandResult& r = cycle.on_command(m, t);
      accepted += r.verdict.accepted() ? 1 : 0;
      cycle.tick(t);
      cycle.status(t);
      if (i >= 150) {  // warm-up: the offset window (100 samples) and every buffer at its size
        operator_new += scope.counted().operator_new;
        eigen += scope.counted().eigen;
      }
    }
  }
  EXPECT_EQ(accepted, 300);
  EXPECT_EQ(cycle.relay().state(), RelayState::kNominal);
  EXPECT_EQ(cycle.timing_msg().controller_id(), id);
  EXPECT_EQ(operator_new, 0);
  EXPECT_EQ(eigen, 0);
}

// The counters see what they are for (a check that cannot fail is a defect): a relay fed a command
// of a new, long controller id allocates (the id is copied into the reused struct and the map).
TEST(RelayCycleNoAlloc, ANewLongControllerIdIsSeen) {
  RelayCycle cycle(Params{}, kRobotHost);
  const edgefly::msg::MpcCommand m = command_msg(1, kT0, "a-controller-id-far-too-long-for-sso");
  test::AllocationScope scope;
  cycle.on_command(m, kT0);
  EXPECT_GE(scope.counted().operator_new, 1);
}

}  // namespace
}  // namespace edgefly::relay
