// The wire contract of every message (see convert.hpp).
#include "edgefly/common/convert.hpp"

#include <cmath>

namespace edgefly::convert {

// The enums that travel as octets carry the IDL constants' values (the names come from the same
// constants: wire_names.hpp). A renumbering in the IDL fails here, at compile time.
namespace rs = edgefly::msg::RelayStatus_Constants;
static_assert(static_cast<std::uint8_t>(RelayState::kWait) == rs::STATE_WAIT);
static_assert(static_cast<std::uint8_t>(RelayState::kNominal) == rs::STATE_NOMINAL);
static_assert(static_cast<std::uint8_t>(RelayState::kCoast) == rs::STATE_COAST);
static_assert(static_cast<std::uint8_t>(RelayState::kFallback) == rs::STATE_FALLBACK);
static_assert(static_cast<std::uint8_t>(RelayState::kLand) == rs::STATE_LAND);
static_assert(static_cast<std::uint8_t>(RelayState::kDisarmed) == rs::STATE_DISARMED);
static_assert(wire::kRelayStateCount == rs::STATE_DISARMED + 1);
namespace cs = edgefly::msg::MpcCommand_Constants;
static_assert(static_cast<std::uint8_t>(CommandStatus::kOk) == cs::STATUS_OK);
static_assert(static_cast<std::uint8_t>(CommandStatus::kMaxIterations) == cs::STATUS_MAX_ITERATIONS);
static_assert(static_cast<std::uint8_t>(CommandStatus::kSafePlan) == cs::STATUS_SAFE_PLAN);
static_assert(wire::kCommandStatusCount == cs::STATUS_SAFE_PLAN + 1);

namespace {
bool finite(double v) { return std::isfinite(v); }
Eigen::Quaterniond yaw_quat(double yaw) { return Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ())); }
double quat_yaw(const geometry_msgs::msg::Quaternion& q) {
  return std::atan2(2.0 * (q.w() * q.z() + q.x() * q.y()), 1.0 - 2.0 * (q.y() * q.y() + q.z() * q.z()));
}
}  // namespace

builtin_interfaces::msg::Time to_msg_time(TimeNs t_ns) {
  builtin_interfaces::msg::Time t;
  TimeNs sec = t_ns / 1000000000LL;
  TimeNs nsec = t_ns % 1000000000LL;
  if (nsec < 0) {
    nsec += 1000000000LL;
    --sec;
  }
  t.sec(static_cast<std::int32_t>(sec));
  t.nanosec(static_cast<std::uint32_t>(nsec));
  return t;
}

TimeNs from_msg_time(const builtin_interfaces::msg::Time& t) {
  return static_cast<TimeNs>(t.sec()) * 1000000000LL + static_cast<TimeNs>(t.nanosec());
}

void to_msg(const OdometrySample& in, const std::string& frame_id, const std::string& child_frame_id,
            nav_msgs::msg::Odometry& out) {
  out.header().stamp(to_msg_time(in.stamp_ns));
  out.header().frame_id(frame_id);
  out.child_frame_id(child_frame_id);
  auto& pose = out.pose().pose();
  pose.position().x(in.p_W.x());
  pose.position().y(in.p_W.y());
  pose.position().z(in.p_W.z());
  pose.orientation().x(in.q_W_B.x());
  pose.orientation().y(in.q_W_B.y());
  pose.orientation().z(in.q_W_B.z());
  pose.orientation().w(in.q_W_B.w());
  auto& tw = out.twist().twist();
  tw.linear().x(in.v_W.x());
  tw.linear().y(in.v_W.y());
  tw.linear().z(in.v_W.z());
  tw.angular().x(in.w_B.x());
  tw.angular().y(in.w_B.y());
  tw.angular().z(in.w_B.z());
}

bool from_msg(const nav_msgs::msg::Odometry& in, OdometrySample& out) {
  const auto& pose = in.pose().pose();
  const auto& tw = in.twist().twist();
  out.stamp_ns = from_msg_time(in.header().stamp());
  out.p_W = {pose.position().x(), pose.position().y(), pose.position().z()};
  out.q_W_B = Eigen::Quaterniond(pose.orientation().w(), pose.orientation().x(), pose.orientation().y(),
                                 pose.orientation().z());
  out.v_W = {tw.linear().x(), tw.linear().y(), tw.linear().z()};
  out.w_B = {tw.angular().x(), tw.angular().y(), tw.angular().z()};
  if (!out.p_W.allFinite() || !out.v_W.allFinite() || !out.w_B.allFinite() || !out.q_W_B.coeffs().allFinite())
    return false;
  if (std::fabs(out.q_W_B.norm() - 1.0) > 1e-3) return false;
  out.q_W_B.normalize();
  return in.header().stamp().nanosec() < 1000000000U;
}

void to_msg(const AttitudeThrustCommand& in, mav_msgs::msg::RollPitchYawrateThrust& out) {
  out.header().stamp(to_msg_time(in.stamp_ns));
  out.header().frame_id("base_link");
  out.roll(in.roll_rad);
  out.pitch(in.pitch_rad);
  out.yaw_rate(in.yaw_rate_rad_s);
  out.thrust().x(0.0);
  out.thrust().y(0.0);
  out.thrust().z(in.thrust_n);
}

bool from_msg(const mav_msgs::msg::RollPitchYawrateThrust& in, AttitudeThrustCommand& out) {
  out.stamp_ns = from_msg_time(in.header().stamp());
  out.roll_rad = in.roll();
  out.pitch_rad = in.pitch();
  out.yaw_rate_rad_s = in.yaw_rate();
  out.thrust_n = in.thrust().z();
  return finite(out.roll_rad) && finite(out.pitch_rad) && finite(out.yaw_rate_rad_s) && finite(out.thrust_n) &&
         finite(in.thrust().x()) && finite(in.thrust().y());
}

void to_msg(const ReferencePreview& in, const std::string& frame_id, trajectory_msgs::msg::MultiDOFJointTrajectory& out) {
  out.header().stamp(to_msg_time(in.stamp_ns));
  out.header().frame_id(frame_id);
  // Set once: assigning a fresh vector of strings would allocate on every message.
  if (out.joint_names().size() != 1 || out.joint_names()[0] != "base_link") out.joint_names({"base_link"});
  auto& points = out.points();
  points.resize(in.samples.size());
  for (std::size_t i = 0; i < in.samples.size(); ++i) {
    const auto& s = in.samples[i];
    auto& pt = points[i];
    pt.transforms().resize(1);
    pt.velocities().resize(1);
    pt.accelerations().resize(1);
    auto& tf = pt.transforms()[0];
    tf.translation().x(s.p_W.x());
    tf.translation().y(s.p_W.y());
    tf.translation().z(s.p_W.z());
    const Eigen::Quaterniond q = yaw_quat(s.yaw_rad);
    tf.rotation().x(q.x());
    tf.rotation().y(q.y());
    tf.rotation().z(q.z());
    tf.rotation().w(q.w());
    auto& v = pt.velocities()[0];
    v.linear().x(s.v_W.x());
    v.linear().y(s.v_W.y());
    v.linear().z(s.v_W.z());
    v.angular().x(0.0);
    v.angular().y(0.0);
    v.angular().z(s.yaw_rate_rad_s);
    auto& a = pt.accelerations()[0];
    a.linear().x(s.a_W.x());
    a.linear().y(s.a_W.y());
    a.linear().z(s.a_W.z());
    a.angular().x(0.0);
    a.angular().y(0.0);
    a.angular().z(0.0);
    const TimeNs from_start = s.t_ns - in.stamp_ns;
    pt.time_from_start().sec(static_cast<std::int32_t>(from_start / 1000000000LL));
    pt.time_from_start().nanosec(static_cast<std::uint32_t>(from_start % 1000000000LL));
  }
}

bool from_msg(const trajectory_msgs::msg::MultiDOFJointTrajectory& in, ReferencePreview& out) {
  const auto& points = in.points();
  if (points.empty()) return false;
  out.stamp_ns = from_msg_time(in.header().stamp());
  out.samples.resize(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto& pt = points[i];
    if (pt.transforms().empty() || pt.velocities().empty() || pt.accelerations().empty()) return false;
    auto& s = out.samples[i];
    const auto& tf = pt.transforms()[0];
    s.t_ns = out.stamp_ns + static_cast<TimeNs>(pt.time_from_start().sec()) * 1000000000LL +
             static_cast<TimeNs>(pt.time_from_start().nanosec());
    s.p_W = {tf.translation().x(), tf.translation().y(), tf.translation().z()};
    s.yaw_rad = quat_yaw(tf.rotation());
    s.v_W = {pt.velocities()[0].linear().x(), pt.velocities()[0].linear().y(), pt.velocities()[0].linear().z()};
    s.yaw_rate_rad_s = pt.velocities()[0].angular().z();
    s.a_W = {pt.accelerations()[0].linear().x(), pt.accelerations()[0].linear().y(),
             pt.accelerations()[0].linear().z()};
    if (!s.p_W.allFinite() || !s.v_W.allFinite() || !s.a_W.allFinite() || !finite(s.yaw_rad) ||
        !finite(s.yaw_rate_rad_s))
      return false;
  }
  if (points.size() >= 2) {
    const TimeNs dt = out.samples[1].t_ns - out.samples[0].t_ns;
    if (dt <= 0) return false;
    for (std::size_t i = 1; i < points.size(); ++i)
      if (std::llabs((out.samples[i].t_ns - out.samples[i - 1].t_ns) - dt) > 1000) return false;
    out.dt_s = ns_to_s(dt);
  }
  return true;
}

void to_msg(const ReferenceSample& in, const std::string& frame_id, geometry_msgs::msg::PoseStamped& out) {
  out.header().stamp(to_msg_time(in.t_ns));
  out.header().frame_id(frame_id);
  out.pose().position().x(in.p_W.x());
  out.pose().position().y(in.p_W.y());
  out.pose().position().z(in.p_W.z());
  const Eigen::Quaterniond q = yaw_quat(in.yaw_rad);
  out.pose().orientation().x(q.x());
  out.pose().orientation().y(q.y());
  out.pose().orientation().z(q.z());
  out.pose().orientation().w(q.w());
}

bool from_msg(const geometry_msgs::msg::PoseStamped& in, ReferenceSample& out) {
  const auto& p = in.pose().position();
  const auto& q = in.pose().orientation();
  out = ReferenceSample{};
  out.t_ns = from_msg_time(in.header().stamp());
  out.p_W = {p.x(), p.y(), p.z()};
  out.yaw_rad = quat_yaw(q);
  const double norm = std::sqrt(q.w() * q.w() + q.x() * q.x() + q.y() * q.y() + q.z() * q.z());
  return out.p_W.allFinite() && finite(out.yaw_rad) && std::fabs(norm - 1.0) <= 1e-3;
}

void to_msg(const PlanStep& in, edgefly::msg::PlanInput& out) {
  out.thrust_mps2(in.thrust_mps2);
  out.roll_rad(in.roll_rad);
  out.pitch_rad(in.pitch_rad);
  out.yaw_rate_rad_s(in.yaw_rate_rad_s);
}

void from_msg(const edgefly::msg::PlanInput& in, PlanStep& out) {
  out = {in.thrust_mps2(), in.roll_rad(), in.pitch_rad(), in.yaw_rate_rad_s()};
}

void to_msg(const MpcCommand& in, edgefly::msg::MpcCommand& out) {
  out.header().frame_id("world");
  out.seq(in.seq);
  out.controller_id(in.controller_id);
  out.edge_host_id(in.edge_host_id);
  out.odom_stamp(to_msg_time(in.odom_stamp_ns));
  out.odom_receive_stamp(to_msg_time(in.odom_receive_ns));
  out.solve_start_stamp(to_msg_time(in.solve_start_ns));
  out.solve_end_stamp(to_msg_time(in.solve_end_ns));
  set_send_stamp(in.send_ns, out);
  out.plan_start_stamp(to_msg_time(in.plan_start_ns));
  out.dt_s(in.dt_s);
  out.delay_compensation_s(in.delay_compensation_s);
  auto& plan = out.plan();
  plan.resize(in.plan.size());  // capacity kept: no allocation once the plan length is reached
  for (std::size_t k = 0; k < in.plan.size(); ++k) to_msg(in.plan[k], plan[k]);
  out.status(in.status);
  out.iterations(in.iterations);
  out.cost(in.cost);
}

void set_send_stamp(TimeNs send_ns, edgefly::msg::MpcCommand& out) {
  out.send_stamp(to_msg_time(send_ns));
  out.header().stamp(out.send_stamp());
}

void from_msg(const edgefly::msg::MpcCommand& in, MpcCommand& out) {
  out.controller_id = in.controller_id();  // capacity kept
  out.seq = in.seq();
  out.edge_host_id = in.edge_host_id();
  out.odom_stamp_ns = from_msg_time(in.odom_stamp());
  out.odom_receive_ns = from_msg_time(in.odom_receive_stamp());
  out.solve_start_ns = from_msg_time(in.solve_start_stamp());
  out.solve_end_ns = from_msg_time(in.solve_end_stamp());
  out.send_ns = from_msg_time(in.send_stamp());
  out.plan_start_ns = from_msg_time(in.plan_start_stamp());
  out.dt_s = in.dt_s();
  out.delay_compensation_s = in.delay_compensation_s();
  out.plan.resize(in.plan().size());  // capacity kept (the relay reserves validation.max_plan_steps)
  for (std::size_t k = 0; k < in.plan().size(); ++k) from_msg(in.plan()[k], out.plan[k]);
  out.status = in.status();
  out.iterations = in.iterations();
  out.cost = in.cost();
}

void to_msg(const MpcDiagnosticsSample& in, edgefly::msg::MpcDiagnostics& out) {
  out.header().stamp(to_msg_time(in.stamp_ns));
  out.controller_id(in.controller_id);
  out.backend(in.backend);
  out.seq(in.seq);
  out.status(in.status);
  out.iterations(in.iterations);
  out.cost(in.cost);
  out.solve_time_us(in.solve_time_us);
  out.max_defect(in.max_defect);
  out.delay_compensation_s(in.delay_compensation_s);
  out.horizon_steps(in.horizon_steps);
  out.solves(in.solves);
  out.odom_rejected_nonfinite(in.odom_rejected.nonfinite);
  out.odom_rejected_stale(in.odom_rejected.stale);
  out.odom_rejected_order(in.odom_rejected.order);
  out.odom_rejected_range(in.odom_rejected.range);
  out.odom_rejected_future(in.odom_rejected.future);
  out.ref_rejected(in.ref_rejected);
  out.solver_failures(in.solver_failures);
}

void from_msg(const edgefly::msg::MpcDiagnostics& in, MpcDiagnosticsSample& out) {
  out.stamp_ns = from_msg_time(in.header().stamp());
  out.controller_id = in.controller_id();
  out.backend = in.backend();
  out.seq = in.seq();
  out.status = in.status();
  out.iterations = in.iterations();
  out.cost = in.cost();
  out.solve_time_us = in.solve_time_us();
  out.max_defect = in.max_defect();
  out.delay_compensation_s = in.delay_compensation_s();
  out.horizon_steps = in.horizon_steps();
  out.solves = in.solves();
  out.odom_rejected.nonfinite = in.odom_rejected_nonfinite();
  out.odom_rejected.stale = in.odom_rejected_stale();
  out.odom_rejected.order = in.odom_rejected_order();
  out.odom_rejected.range = in.odom_rejected_range();
  out.odom_rejected.future = in.odom_rejected_future();
  out.ref_rejected = in.ref_rejected();
  out.solver_failures = in.solver_failures();
}

void to_msg(const LoopTimingSample& in, edgefly::msg::LoopTiming& out) {
  out.header().stamp(to_msg_time(in.stamp_ns));
  out.controller_id(in.controller_id);
  out.seq(in.seq);
  out.t_ttre_ms(in.t_ttre_ms);
  out.t_exec_ms(in.t_exec_ms);
  out.t_tter_ms(in.t_tter_ms);
  out.rtt_ms(in.rtt_ms);
  out.solve_ms(in.solve_ms);
  out.clock_offset_ms(in.clock_offset_ms);
  out.offset_exact(in.offset_exact);
}

void from_msg(const edgefly::msg::LoopTiming& in, LoopTimingSample& out) {
  out.stamp_ns = from_msg_time(in.header().stamp());
  out.controller_id = in.controller_id();
  out.seq = in.seq();
  out.t_ttre_ms = in.t_ttre_ms();
  out.t_exec_ms = in.t_exec_ms();
  out.t_tter_ms = in.t_tter_ms();
  out.rtt_ms = in.rtt_ms();
  out.solve_ms = in.solve_ms();
  out.clock_offset_ms = in.clock_offset_ms();
  out.offset_exact = in.offset_exact();
}

void to_msg(const RelayStatusSample& in, edgefly::msg::RelayStatus& out) {
  out.header().stamp(to_msg_time(in.stamp_ns));
  out.state(static_cast<std::uint8_t>(in.state));
  out.active_controller(in.active_controller);
  out.state_changes(in.state_changes);
  out.controller_switches(in.controller_switches);
  out.accepted(in.accepted);
  out.rejected_stale(in.rejected_stale);
  out.rejected_order(in.rejected_order);
  out.rejected_nonfinite(in.rejected_nonfinite);
  out.rejected_range(in.rejected_range);
  out.rejected_coverage(in.rejected_coverage);
  out.odom_rejected(in.odom_rejected);
  out.last_command_rtt_ms(in.last_command_rtt_ms);
  to_msg(in.applied, out.applied());
  out.applied_from_plan(in.applied_from_plan);
  out.applied_seq(in.applied_seq);
}

bool from_msg(const edgefly::msg::RelayStatus& in, RelayStatusSample& out) {
  out.stamp_ns = from_msg_time(in.header().stamp());
  out.state = static_cast<RelayState>(in.state());
  out.active_controller = in.active_controller();
  out.state_changes = in.state_changes();
  out.controller_switches = in.controller_switches();
  out.accepted = in.accepted();
  out.rejected_stale = in.rejected_stale();
  out.rejected_order = in.rejected_order();
  out.rejected_nonfinite = in.rejected_nonfinite();
  out.rejected_range = in.rejected_range();
  out.rejected_coverage = in.rejected_coverage();
  out.odom_rejected = in.odom_rejected();
  out.last_command_rtt_ms = in.last_command_rtt_ms();
  from_msg(in.applied(), out.applied);
  out.applied_from_plan = in.applied_from_plan();
  out.applied_seq = in.applied_seq();
  // A state off the wire's list, or a non-finite applied input, is not a status to act on.
  return in.state() < wire::kRelayStateCount && std::isfinite(out.applied.thrust_mps2) &&
         std::isfinite(out.applied.roll_rad) && std::isfinite(out.applied.pitch_rad) &&
         std::isfinite(out.applied.yaw_rate_rad_s);
}

}  // namespace edgefly::convert
