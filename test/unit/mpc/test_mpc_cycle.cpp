// MpcCycle, the per-cycle path edgefly-mpc and every vehicle of edgefly-mpc-fleet run: the same
// rogue odometry is refused and counted by reason (metrics included) while genuine odometry is
// solved, and one cycle - odometry, reference and timing messages in, gate, controller step,
// command and diagnostics messages out - allocates nothing once warm: neither through operator new
// nor through Eigen's heap (alloc_check.hpp; this binary recompiles the libraries to see the latter).
#include "alloc_check.hpp"
#include "mpc_test_support.hpp"

#include <edgefly/common/clock.hpp>
#include <edgefly/common/convert.hpp>
#include <edgefly/mpc/mpc_cycle.hpp>

#include <gtest/gtest.h>

#include <regex>
#include <string>

namespace edgefly::mpc {
namespace {

constexpr TimeNs kMs = 1'000'000;

/// The value of one series in a Prometheus text rendering (-1 if absent).
double metric(const std::string& text, const std::string& series) {
  const auto at = text.find(series + " ");
  return at == std::string::npos ? -1.0 : std::stod(text.substr(at + series.size() + 1));
}

/// A hover at (x, 0, 2) stamped now on the wall clock (the gate's clocks are real here).
struct Loop {
  Params p;
  test::Plant plant{p};
  nav_msgs::msg::Odometry odom_msg;
  trajectory_msgs::msg::MultiDOFJointTrajectory ref_msg;
  edgefly::msg::LoopTiming timing_msg;
  TimeNs t0 = now_wall_ns();

  Loop() {
    plant.x = test::hover_state({2.0, 0.0, 2.0});
    plant.t_ns = t0;
  }
  /// The odometry message of the plant now, its stamp shifted by dt_ns.
  const nav_msgs::msg::Odometry& odometry(TimeNs dt_ns = 0) {
    OdometrySample s = plant.odometry();
    s.stamp_ns += dt_ns;
    convert::to_msg(s, "world", "uav1/base_link", odom_msg);
    return odom_msg;
  }
  const trajectory_msgs::msg::MultiDOFJointTrajectory& reference(const ReferencePreview& preview) {
    convert::to_msg(preview, "world", ref_msg);
    return ref_msg;
  }
  /// The paper's circle, started at t0 where the plant hovers (its t = 0 point).
  ReferencePreview preview() const {
    const double t0_s = ns_to_s(t0);
    return test::preview([t0_s](double t_s) { return test::circle(t_s - t0_s); }, plant.t_ns, p.dt_s,
                         p.reference_preview_s);
  }
};

TEST(MpcCycle, RefusesTheRogueOdometryByReasonAndSolvesTheGenuine) {
  metrics::Registry registry;
  Loop loop;
  GateParams synchronized;
  synchronized.clocks = "synchronized";  // the future and stale checks compare the two clocks
  MpcCycle cycle(loop.p, synchronized, CycleOptions{"mpc-a", 1, 1}, registry, "vehicle=\"uav7\"");
  const ReferencePreview preview = loop.preview();
  cycle.commit_reference(cycle.convert_reference(loop.reference(preview)));

  // Genuine first: accepted and solved (the positive control of every refusal below).
  const TimeNs now = now_wall_ns();
  loop.plant.t_ns = now;
  ASSERT_FALSE(cycle.on_odometry(loop.odometry(), now + kMs));
  ASSERT_TRUE(cycle.take());
  const SolveOutcome& out = cycle.solve();
  EXPECT_NE(out.result->status, Status::kSafePlan);
  EXPECT_EQ(cycle.command_msg().plan().size(), static_cast<std::size_t>(loop.p.horizon_steps));
  EXPECT_TRUE(out.diagnostics);  // diagnostics_every 1

  // The rogue kinds, each received now.
  auto rogue = [&](auto&& edit) {
    nav_msgs::msg::Odometry m = loop.odometry(5 * kMs);
    edit(m);
    return cycle.on_odometry(m, now + 6 * kMs);
  };
  EXPECT_EQ(rogue([](auto& m) { m.pose().pose().position().x(NAN); }), OdomReject::kNonFinite);
  EXPECT_EQ(rogue([](auto& m) { m.pose().pose().position().z(1e6); }), OdomReject::kRange);
  EXPECT_EQ(rogue([](auto& m) { m.twist().twist().linear().x(1e4); }), OdomReject::kRange);
  EXPECT_EQ(rogue([&](auto& m) { m.header().stamp(convert::to_msg_time(now + 10'000 * kMs)); }), OdomReject::kFuture);
  EXPECT_EQ(rogue([&](auto& m) { m.header().stamp(convert::to_msg_time(now)); }), OdomReject::kOrder);  // duplicate
  // A sample newer than the last accepted but a second old on the edge clock.
  EXPECT_EQ(cycle.on_odometry(loop.odometry(3 * kMs), now + 1003 * kMs), OdomReject::kStale);
  EXPECT_FALSE(cycle.ready());  // nothing refused became an input

  const OdomRejections& r = cycle.gate().rejected();
  EXPECT_EQ(r.nonfinite, 1u);
  EXPECT_EQ(r.range, 2u);
  EXPECT_EQ(r.future, 1u);
  EXPECT_EQ(r.order, 1u);
  EXPECT_EQ(r.stale, 1u);
  const std::string text = registry.render();
  EXPECT_EQ(metric(text, "edgefly_mpc_odom_rejected_total{vehicle=\"uav7\",reason=\"nonfinite\"}"), 1.0) << text;
  EXPECT_EQ(metric(text, "edgefly_mpc_odom_rejected_total{vehicle=\"uav7\",reason=\"range\"}"), 2.0);
  EXPECT_EQ(metric(text, "edgefly_mpc_odom_rejected_total{vehicle=\"uav7\",reason=\"future\"}"), 1.0);
  EXPECT_EQ(metric(text, "edgefly_mpc_odom_rejected_total{vehicle=\"uav7\",reason=\"order\"}"), 1.0);
  EXPECT_EQ(metric(text, "edgefly_mpc_odom_rejected_total{vehicle=\"uav7\",reason=\"stale\"}"), 1.0);
  EXPECT_EQ(metric(text, "edgefly_mpc_solves_total{vehicle=\"uav7\"}"), 1.0);

  // Genuine again after the flood: accepted and solved, and the diagnostics carry every reason.
  ASSERT_FALSE(cycle.on_odometry(loop.odometry(10 * kMs), now + 11 * kMs));
  ASSERT_TRUE(cycle.take());
  cycle.solve();
  EXPECT_EQ(cycle.diagnostics_msg().odom_rejected_range(), 2u);
  EXPECT_EQ(cycle.diagnostics_msg().odom_rejected_future(), 1u);
  EXPECT_EQ(cycle.diagnostics_msg().odom_rejected_stale(), 1u);
  EXPECT_EQ(cycle.solves(), 2u);
}

TEST(MpcCycle, TimingOfAnotherControllerIsIgnored) {
  metrics::Registry registry;
  Params p;
  GateParams g;
  MpcCycle cycle(p, g, CycleOptions{"mpc-a", 1, 10}, registry, "");
  edgefly::msg::LoopTiming m;
  m.controller_id("mpc-b");
  m.rtt_ms(50.0);
  for (int i = 0; i < 10; ++i) cycle.on_loop_timing(m);
  EXPECT_EQ(cycle.gate().rtt_filter().count(), 0u);
  m.controller_id("mpc-a");
  m.rtt_ms(2.0);
  for (int i = 0; i < 10; ++i) cycle.on_loop_timing(m);
  EXPECT_DOUBLE_EQ(cycle.gate().delay_s(), 0.002);
}

TEST(MpcCycleNoAlloc, OneCycleAllocatesNothingOnceWarm) {
  metrics::Registry registry;
  Loop loop;
  // diagnostics every other solve: both branches of the cycle run in the counted region
  MpcCycle cycle(loop.p, GateParams{}, CycleOptions{"mpc-replica-with-a-long-name", 1, 2}, registry, "vehicle=\"uav1\"");
  edgefly::msg::LoopTiming timing;
  timing.controller_id("mpc-replica-with-a-long-name");
  timing.rtt_ms(0.6);
  edgefly::msg::RelayStatus status;  // the relay's feedback: playing this replica's plans
  status.state(edgefly::msg::RelayStatus_Constants::STATE_NOMINAL);
  status.active_controller("mpc-replica-with-a-long-name");
  status.applied_from_plan(true);
  status.applied().thrust_mps2(9.81);
  long operator_new = 0, eigen = 0;
  int solved = 0;
  for (int i = 0; i < 80; ++i) {
    const ReferencePreview preview = loop.preview();  // the test's own helper allocates: outside
    // A 100 Hz stream (the plant's clock), each sample received 1 ms after its stamp.
    const TimeNs receive = loop.plant.t_ns + kMs;
    const bool counted = i >= 30;  // warm-up: first solves, storage reaching its size
    {
      edgefly::test::AllocationScope scope;
      cycle.commit_reference(cycle.convert_reference(loop.reference(preview)));
      cycle.on_loop_timing(timing);
      status.header().stamp(convert::to_msg_time(loop.plant.t_ns - 5 * kMs));
      status.applied_seq(cycle.command_msg().seq());
      EXPECT_TRUE(cycle.on_relay_status(status));
      const bool ok = !cycle.on_odometry(loop.odometry(), receive);
      if (ok && cycle.take()) {
        const SolveOutcome& out = cycle.solve();
        loop.plant.apply(out.result->plan[0], loop.p.dt_s);  // advances the plant's clock by 10 ms
        ++solved;
        EXPECT_NE(out.result->status, Status::kSafePlan);
      }
      if (counted) {
        operator_new += scope.counted().operator_new;
        eigen += scope.counted().eigen;
      }
    }
  }
  EXPECT_EQ(solved, 80);  // the stream at rate_hz: every sample solved
  EXPECT_EQ(operator_new, 0);
  EXPECT_EQ(eigen, 0);
}

// The counters see what they are for (a check that cannot fail is a defect).
TEST(MpcCycleNoAlloc, TheCountersSeeBothKindsOfAllocation) {
  edgefly::test::AllocationScope scope;
  auto* v = new std::vector<double>(10);
  const Eigen::MatrixXd m = Eigen::MatrixXd::Ones(50, 50);  // Eigen's heap, through malloc
  const auto counted = scope.counted();
  delete v;
  EXPECT_GE(counted.operator_new, 1);
  EXPECT_GE(counted.eigen, 1);
  EXPECT_EQ(m.sum(), 2500.0);
}

}  // namespace
}  // namespace edgefly::mpc
