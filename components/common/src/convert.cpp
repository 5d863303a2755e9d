#include "edgefly/common/convert.hpp"

#include <cmath>

namespace edgefly::convert {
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
  out.joint_names({"base_link"});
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

}  // namespace edgefly::convert
