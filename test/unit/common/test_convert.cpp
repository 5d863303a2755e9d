// The wire contract (edgefly/common/convert.hpp): every IDL message round-trips through its domain
// type and back field for field, the from_msg checks refuse what they promise to refuse (with the
// same message accepted before it is broken: the positive control), and the names on the wire are
// the IDL constants'.
#include "edgefly/common/convert.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <regex>
#include <sstream>

namespace edgefly::convert {
namespace {

constexpr TimeNs kStamp = 1'700'000'000'123'456'789LL;  // a wall-clock stamp with every digit used

OdometrySample odometry() {
  OdometrySample s;
  s.stamp_ns = kStamp;
  s.p_W = {1.25, -2.5, 3.75};
  s.v_W = {0.5, -0.25, 0.125};
  s.q_W_B = Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()));
  s.w_B = {0.01, -0.02, 0.03};
  return s;
}

ReferencePreview preview(int n) {
  ReferencePreview p;
  p.stamp_ns = kStamp;
  p.dt_s = 0.01;
  for (int i = 0; i < n; ++i) {
    ReferenceSample r;
    r.t_ns = kStamp + i * 10'000'000LL;
    r.p_W = {std::cos(0.1 * i), std::sin(0.1 * i), 1.5 + 0.01 * i};
    r.v_W = {-0.1 * std::sin(0.1 * i), 0.1 * std::cos(0.1 * i), 0.01};
    r.a_W = {-0.01 * std::cos(0.1 * i), -0.01 * std::sin(0.1 * i), 0.0};
    r.yaw_rad = 0.5 - 0.02 * i;
    r.yaw_rate_rad_s = -2.0;
    p.samples.push_back(r);
  }
  return p;
}

MpcCommand command() {
  MpcCommand c;
  c.controller_id = "mpc-standby-replica-b";  // longer than the short-string buffer
  c.seq = 1'700'000'000'123'456ULL;
  c.edge_host_id = 0xfeedface12345678ULL;
  c.odom_stamp_ns = kStamp;
  c.odom_receive_ns = kStamp + 111'000;
  c.solve_start_ns = kStamp + 222'000;
  c.solve_end_ns = kStamp + 333'000;
  c.send_ns = kStamp + 444'000;
  c.plan_start_ns = kStamp + 5'000'000;
  c.dt_s = 0.01;
  c.delay_compensation_s = 0.005;
  for (int k = 0; k < 100; ++k) c.plan.push_back({9.8 + 0.01 * k, 0.001 * k, -0.002 * k, 0.003 * k});
  c.status = static_cast<std::uint8_t>(CommandStatus::kMaxIterations);
  c.iterations = 7;
  c.cost = 12.5;
  return c;
}

void expect_eq(const OdometrySample& a, const OdometrySample& b) {
  EXPECT_EQ(a.stamp_ns, b.stamp_ns);
  EXPECT_EQ(a.p_W, b.p_W);
  EXPECT_EQ(a.v_W, b.v_W);
  EXPECT_EQ(a.w_B, b.w_B);
  EXPECT_NEAR(a.q_W_B.angularDistance(b.q_W_B), 0.0, 1e-12);
}

void expect_eq(const PlanStep& a, const PlanStep& b) {
  EXPECT_EQ(a.thrust_mps2, b.thrust_mps2);
  EXPECT_EQ(a.roll_rad, b.roll_rad);
  EXPECT_EQ(a.pitch_rad, b.pitch_rad);
  EXPECT_EQ(a.yaw_rate_rad_s, b.yaw_rate_rad_s);
}

TEST(ConvertTime, RoundTripsNegativeAndPositiveStamps) {
  for (const TimeNs t : {TimeNs{0}, kStamp, TimeNs{-1}, TimeNs{-1'500'000'001}, TimeNs{999'999'999}}) {
    const auto m = to_msg_time(t);
    EXPECT_LT(m.nanosec(), 1'000'000'000U);
    EXPECT_EQ(from_msg_time(m), t) << t;
  }
}

TEST(ConvertOdometry, RoundTripsAndRefusesBrokenSamples) {
  const OdometrySample in = odometry();
  nav_msgs::msg::Odometry m;
  to_msg(in, "world", "uav1/base_link", m);
  EXPECT_EQ(m.header().frame_id(), "world");
  EXPECT_EQ(m.child_frame_id(), "uav1/base_link");
  OdometrySample out;
  ASSERT_TRUE(from_msg(m, out));  // the positive control of the refusals below
  expect_eq(in, out);

  nav_msgs::msg::Odometry bad = m;
  bad.pose().pose().position().y(NAN);
  EXPECT_FALSE(from_msg(bad, out));
  bad = m;
  bad.twist().twist().angular().z(INFINITY);
  EXPECT_FALSE(from_msg(bad, out));
  bad = m;
  bad.pose().pose().orientation().w(bad.pose().pose().orientation().w() + 0.1);  // not unit length
  EXPECT_FALSE(from_msg(bad, out));
  bad = m;
  bad.header().stamp().nanosec(1'000'000'000U);
  EXPECT_FALSE(from_msg(bad, out));
}

TEST(ConvertAttitude, RoundTripsAndRefusesNonFinite) {
  AttitudeThrustCommand in;
  in.stamp_ns = kStamp;
  in.roll_rad = 0.1;
  in.pitch_rad = -0.2;
  in.yaw_rate_rad_s = 0.3;
  in.thrust_n = 14.7;
  mav_msgs::msg::RollPitchYawrateThrust m;
  to_msg(in, m);
  AttitudeThrustCommand out;
  ASSERT_TRUE(from_msg(m, out));
  EXPECT_EQ(out.stamp_ns, in.stamp_ns);
  EXPECT_EQ(out.roll_rad, in.roll_rad);
  EXPECT_EQ(out.pitch_rad, in.pitch_rad);
  EXPECT_EQ(out.yaw_rate_rad_s, in.yaw_rate_rad_s);
  EXPECT_EQ(out.thrust_n, in.thrust_n);
  m.thrust().x(NAN);  // not carried into the domain type, still refused
  EXPECT_FALSE(from_msg(m, out));
}

TEST(ConvertReference, RoundTripsAndRefusesUnevenOrBrokenPreviews) {
  const ReferencePreview in = preview(150);
  trajectory_msgs::msg::MultiDOFJointTrajectory m;
  to_msg(in, "world", m);
  ASSERT_EQ(m.points().size(), 150u);
  ASSERT_EQ(m.joint_names().size(), 1u);
  ReferencePreview out;
  ASSERT_TRUE(from_msg(m, out));
  EXPECT_EQ(out.stamp_ns, in.stamp_ns);
  EXPECT_NEAR(out.dt_s, in.dt_s, 1e-12);
  ASSERT_EQ(out.samples.size(), in.samples.size());
  for (std::size_t i = 0; i < in.samples.size(); ++i) {
    const auto& a = in.samples[i];
    const auto& b = out.samples[i];
    EXPECT_EQ(a.t_ns, b.t_ns);
    EXPECT_EQ(a.p_W, b.p_W);
    EXPECT_EQ(a.v_W, b.v_W);
    EXPECT_EQ(a.a_W, b.a_W);
    EXPECT_NEAR(a.yaw_rad, b.yaw_rad, 1e-12);  // through a quaternion
    EXPECT_EQ(a.yaw_rate_rad_s, b.yaw_rate_rad_s);
  }
  // Converting again into the same message reuses it (the joint name is set once, not rebuilt).
  to_msg(in, "world", m);
  EXPECT_EQ(m.joint_names().size(), 1u);

  auto bad = m;
  bad.points()[7].time_from_start().nanosec(bad.points()[7].time_from_start().nanosec() + 5000);
  EXPECT_FALSE(from_msg(bad, out));
  bad = m;
  bad.points()[3].accelerations()[0].linear().z(NAN);
  EXPECT_FALSE(from_msg(bad, out));
  bad = m;
  bad.points().clear();
  EXPECT_FALSE(from_msg(bad, out));
}

TEST(ConvertPoseStamped, RoundTripsPositionHeadingAndStamp) {
  ReferenceSample in = preview(1).samples.front();
  in.yaw_rad = -2.75;
  geometry_msgs::msg::PoseStamped m;
  to_msg(in, "world", m);
  EXPECT_EQ(m.header().frame_id(), "world");
  ReferenceSample out;
  ASSERT_TRUE(from_msg(m, out));
  EXPECT_EQ(out.t_ns, in.t_ns);
  EXPECT_EQ(out.p_W, in.p_W);
  EXPECT_NEAR(out.yaw_rad, in.yaw_rad, 1e-12);
  EXPECT_EQ(out.v_W, Eigen::Vector3d::Zero());  // a pose carries no velocity
  m.pose().position().x(NAN);
  EXPECT_FALSE(from_msg(m, out));
}

TEST(ConvertPlanInput, RoundTrips) {
  const PlanStep in{11.5, 0.25, -0.125, 0.75};
  edgefly::msg::PlanInput m;
  to_msg(in, m);
  PlanStep out;
  from_msg(m, out);
  expect_eq(in, out);
}

TEST(ConvertMpcCommand, RoundTripsEveryFieldWithItsPlan) {
  const MpcCommand in = command();
  edgefly::msg::MpcCommand m;
  to_msg(in, m);
  EXPECT_EQ(m.header().frame_id(), "world");
  EXPECT_EQ(from_msg_time(m.header().stamp()), in.send_ns);  // header stamp = send stamp
  MpcCommand out;
  from_msg(m, out);
  EXPECT_EQ(out.controller_id, in.controller_id);
  EXPECT_EQ(out.seq, in.seq);
  EXPECT_EQ(out.edge_host_id, in.edge_host_id);
  EXPECT_EQ(out.odom_stamp_ns, in.odom_stamp_ns);
  EXPECT_EQ(out.odom_receive_ns, in.odom_receive_ns);
  EXPECT_EQ(out.solve_start_ns, in.solve_start_ns);
  EXPECT_EQ(out.solve_end_ns, in.solve_end_ns);
  EXPECT_EQ(out.send_ns, in.send_ns);
  EXPECT_EQ(out.plan_start_ns, in.plan_start_ns);
  EXPECT_EQ(out.dt_s, in.dt_s);
  EXPECT_EQ(out.delay_compensation_s, in.delay_compensation_s);
  ASSERT_EQ(out.plan.size(), in.plan.size());
  for (std::size_t k = 0; k < in.plan.size(); ++k) expect_eq(in.plan[k], out.plan[k]);
  EXPECT_EQ(out.status, in.status);
  EXPECT_EQ(out.iterations, in.iterations);
  EXPECT_EQ(out.cost, in.cost);

  // The send stamp alone, set at the last moment, moves the header with it.
  set_send_stamp(kStamp + 999'000, m);
  EXPECT_EQ(from_msg_time(m.send_stamp()), kStamp + 999'000);
  EXPECT_EQ(from_msg_time(m.header().stamp()), kStamp + 999'000);

  // from_msg copies garbage as it came (judging it is the relay's validator's job): a shorter plan
  // shrinks the reused struct, an unknown status stays unknown.
  m.plan().resize(3);
  m.status(200);
  from_msg(m, out);
  EXPECT_EQ(out.plan.size(), 3u);
  EXPECT_EQ(out.status, 200);
}

TEST(ConvertMpcDiagnostics, RoundTripsEveryField) {
  MpcDiagnosticsSample in;
  in.stamp_ns = kStamp;
  in.controller_id = "mpc-a";
  in.backend = "riccati";
  in.seq = 42;
  in.status = 2;
  in.iterations = 3;
  in.cost = 1.5;
  in.solve_time_us = 123.25;
  in.max_defect = 1e-7;
  in.delay_compensation_s = 0.004;
  in.horizon_steps = 100;
  in.solves = 1000;
  in.odom_rejected = {1, 2, 3, 4, 5};
  in.ref_rejected = 6;
  in.solver_failures = 7;
  edgefly::msg::MpcDiagnostics m;
  to_msg(in, m);
  MpcDiagnosticsSample out;
  from_msg(m, out);
  EXPECT_EQ(out.stamp_ns, in.stamp_ns);
  EXPECT_EQ(out.controller_id, in.controller_id);
  EXPECT_EQ(out.backend, in.backend);
  EXPECT_EQ(out.seq, in.seq);
  EXPECT_EQ(out.status, in.status);
  EXPECT_EQ(out.iterations, in.iterations);
  EXPECT_EQ(out.cost, in.cost);
  EXPECT_EQ(out.solve_time_us, in.solve_time_us);
  EXPECT_EQ(out.max_defect, in.max_defect);
  EXPECT_EQ(out.delay_compensation_s, in.delay_compensation_s);
  EXPECT_EQ(out.horizon_steps, in.horizon_steps);
  EXPECT_EQ(out.solves, in.solves);
  EXPECT_EQ(out.odom_rejected.nonfinite, 1u);
  EXPECT_EQ(out.odom_rejected.range, 2u);
  EXPECT_EQ(out.odom_rejected.future, 3u);
  EXPECT_EQ(out.odom_rejected.order, 4u);
  EXPECT_EQ(out.odom_rejected.stale, 5u);
  EXPECT_EQ(out.ref_rejected, in.ref_rejected);
  EXPECT_EQ(out.solver_failures, in.solver_failures);
  // Each reason in its own field of the message.
  EXPECT_EQ(m.odom_rejected_range(), 2u);
  EXPECT_EQ(m.odom_rejected_future(), 3u);
}

TEST(ConvertLoopTiming, RoundTripsEveryField) {
  LoopTimingSample in;
  in.stamp_ns = kStamp;
  in.controller_id = "mpc-b";
  in.seq = 9;
  in.t_ttre_ms = 0.1;
  in.t_exec_ms = 0.2;
  in.t_tter_ms = 0.3;
  in.rtt_ms = 0.6;
  in.solve_ms = 0.15;
  in.clock_offset_ms = -3600000.25;
  in.offset_exact = true;
  edgefly::msg::LoopTiming m;
  to_msg(in, m);
  LoopTimingSample out;
  from_msg(m, out);
  EXPECT_EQ(out.stamp_ns, in.stamp_ns);
  EXPECT_EQ(out.controller_id, in.controller_id);
  EXPECT_EQ(out.seq, in.seq);
  EXPECT_EQ(out.t_ttre_ms, in.t_ttre_ms);
  EXPECT_EQ(out.t_exec_ms, in.t_exec_ms);
  EXPECT_EQ(out.t_tter_ms, in.t_tter_ms);
  EXPECT_EQ(out.rtt_ms, in.rtt_ms);
  EXPECT_EQ(out.solve_ms, in.solve_ms);
  EXPECT_EQ(out.clock_offset_ms, in.clock_offset_ms);
  EXPECT_EQ(out.offset_exact, in.offset_exact);
}

TEST(ConvertRelayStatus, RoundTripsEveryFieldAndRefusesAnUnknownStateOrANonFiniteInput) {
  RelayStatusSample in;
  in.stamp_ns = kStamp;
  in.state = RelayState::kFallback;
  in.active_controller = "mpc-a";
  in.state_changes = 3;
  in.controller_switches = 1;
  in.accepted = 1000;
  in.rejected_stale = 1;
  in.rejected_order = 2;
  in.rejected_nonfinite = 3;
  in.rejected_range = 4;
  in.rejected_coverage = 5;
  in.odom_rejected = 6;
  in.last_command_rtt_ms = 0.75;
  in.applied = {9.5, 0.01, -0.02, 0.03};
  in.applied_from_plan = true;
  in.applied_seq = 1234567;
  edgefly::msg::RelayStatus m;
  to_msg(in, m);
  EXPECT_EQ(m.state(), edgefly::msg::RelayStatus_Constants::STATE_FALLBACK);
  EXPECT_EQ(m.last_command_rtt_ms(), 0.75);
  RelayStatusSample out;
  ASSERT_TRUE(from_msg(m, out));
  EXPECT_EQ(out.stamp_ns, in.stamp_ns);
  EXPECT_EQ(out.state, in.state);
  EXPECT_EQ(out.active_controller, in.active_controller);
  EXPECT_EQ(out.state_changes, in.state_changes);
  EXPECT_EQ(out.controller_switches, in.controller_switches);
  EXPECT_EQ(out.accepted, in.accepted);
  EXPECT_EQ(out.rejected_stale, in.rejected_stale);
  EXPECT_EQ(out.rejected_order, in.rejected_order);
  EXPECT_EQ(out.rejected_nonfinite, in.rejected_nonfinite);
  EXPECT_EQ(out.rejected_range, in.rejected_range);
  EXPECT_EQ(out.rejected_coverage, in.rejected_coverage);
  EXPECT_EQ(out.odom_rejected, in.odom_rejected);
  EXPECT_EQ(out.last_command_rtt_ms, in.last_command_rtt_ms);
  EXPECT_EQ(out.applied.thrust_mps2, in.applied.thrust_mps2);
  EXPECT_EQ(out.applied.roll_rad, in.applied.roll_rad);
  EXPECT_EQ(out.applied.pitch_rad, in.applied.pitch_rad);
  EXPECT_EQ(out.applied.yaw_rate_rad_s, in.applied.yaw_rate_rad_s);
  EXPECT_EQ(out.applied_from_plan, in.applied_from_plan);
  EXPECT_EQ(out.applied_seq, in.applied_seq);
  m.applied().roll_rad(std::numeric_limits<double>::quiet_NaN());
  EXPECT_FALSE(from_msg(m, out));  // the MPC would predict with it
  m.applied().roll_rad(0.01);
  EXPECT_TRUE(from_msg(m, out));   // control: the same message with a finite input
  m.state(6);  // one past DISARMED
  EXPECT_FALSE(from_msg(m, out));
}

// The names C++ prints are the IDL constants' names, by value: read the IDL here, independently of
// the CMake step that generated wire_names.hpp from it.
std::vector<std::pair<int, std::string>> idl_constants(const std::string& file, const std::string& prefix) {
  std::ifstream in(std::string(EDGEFLY_IDL_DIR) + "/edgefly/msg/" + file);
  std::stringstream text;
  text << in.rdbuf();
  const std::string s = text.str();
  const std::regex re("const\\s+octet\\s+" + prefix + "([A-Z_]+)\\s*=\\s*([0-9]+)\\s*;");
  std::vector<std::pair<int, std::string>> out;
  for (auto it = std::sregex_iterator(s.begin(), s.end(), re); it != std::sregex_iterator(); ++it)
    out.emplace_back(std::stoi((*it)[2]), (*it)[1]);
  return out;
}

TEST(WireNames, RelayStatesAndCommandStatusAreTheIdlConstants) {
  const auto states = idl_constants("RelayStatus.idl", "STATE_");
  ASSERT_EQ(states.size(), 6u);
  for (const auto& [value, name] : states) {
    EXPECT_STREQ(wire::relay_state_name(static_cast<std::uint8_t>(value)), name.c_str());
    EXPECT_STREQ(to_string(static_cast<RelayState>(value)), name.c_str());
  }
  EXPECT_STREQ(to_string(RelayState::kFallback), "FALLBACK");
  EXPECT_STREQ(wire::relay_state_name(6), "UNKNOWN");
  EXPECT_STREQ(wire::kRelayStateLegend, "0 WAIT 1 NOMINAL 2 COAST 3 FALLBACK 4 LAND 5 DISARMED");

  const auto status = idl_constants("MpcCommand.idl", "STATUS_");
  ASSERT_EQ(status.size(), 3u);
  for (const auto& [value, name] : status) {
    EXPECT_STREQ(command_status_name(static_cast<std::uint8_t>(value)), name.c_str());
    EXPECT_STREQ(to_string(static_cast<CommandStatus>(value)), name.c_str());
  }
  EXPECT_STREQ(command_status_name(3), "UNKNOWN");
}

}  // namespace
}  // namespace edgefly::convert
