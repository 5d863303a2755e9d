// Base curves, the minimum-jerk ramp-in and the yaw modes; the preview filler.
#include "edgefly/reference_generator/trajectory.hpp"

#include "edgefly/reference_generator/min_jerk.hpp"
#include "edgefly/reference_generator/waypoints.hpp"

#include <array>
#include <limits>
#include <stdexcept>

namespace edgefly::reference {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kInf = std::numeric_limits<double>::infinity();
// Below this horizontal speed the tangent heading is undefined; use the constant yaw instead.
constexpr double kTangentMinSpeed_mps = 1e-6;

Eigen::Vector3d vec3(const std::vector<double>& v, const char* key) {
  if (v.size() != 3) throw std::invalid_argument(std::string(key) + ": expected 3 values [x, y, z]");
  return {v[0], v[1], v[2]};
}
Eigen::Vector2d vec2(const std::vector<double>& v, const char* key) {
  if (v.size() != 2) throw std::invalid_argument(std::string(key) + ": expected 2 values [x, y]");
  return {v[0], v[1]};
}

class HoverPath final : public Path {
 public:
  explicit HoverPath(const Eigen::Vector3d& p_W) : p_W_(p_W) {}
  PathState at(double) const override {
    PathState s;
    s.p_W = p_W_;
    return s;
  }
  double duration_s() const override { return 0.0; }
  double check_span_s() const override { return 0.0; }

 private:
  Eigen::Vector3d p_W_;
};

// A set-point step: the reference jumps (v = a = 0 throughout); the MPC shapes the response.
class StepPath final : public Path {
 public:
  StepPath(const Eigen::Vector3d& p_W, const Eigen::Vector3d& offset_m, double time_s)
      : p_W_(p_W), offset_m_(offset_m), time_s_(time_s) {}
  PathState at(double t_s) const override {
    PathState s;
    s.p_W = t_s < time_s_ ? p_W_ : Eigen::Vector3d(p_W_ + offset_m_);
    return s;
  }
  double duration_s() const override { return time_s_; }
  double check_span_s() const override { return time_s_; }

 private:
  Eigen::Vector3d p_W_, offset_m_;
  double time_s_;
};

// p = c + R [cos th, sin th], th = wt + phase; z = z(t) (constant, or the helix climb).
class CirclePath : public Path {
 public:
  CirclePath(const Eigen::Vector2d& c, double radius_m, double period_s, double z_m, double phase_rad)
      : c_(c), r_(radius_m), w_(2.0 * kPi / period_s), period_s_(period_s), z_m_(z_m), phase_(phase_rad) {}
  PathState at(double t_s) const override {
    const double th = w_ * t_s + phase_, c = std::cos(th), s = std::sin(th);
    PathState st;
    st.p_W = {c_.x() + r_ * c, c_.y() + r_ * s, z_m_};
    st.v_W = {-r_ * w_ * s, r_ * w_ * c, 0.0};
    st.a_W = {-r_ * w_ * w_ * c, -r_ * w_ * w_ * s, 0.0};
    return st;
  }
  double duration_s() const override { return kInf; }
  double check_span_s() const override { return period_s_; }

 protected:
  Eigen::Vector2d c_;
  double r_, w_, period_s_, z_m_, phase_;
};

// The circle climbing linearly z0 -> z1 over D, then circling at z1 (the helix the paper flies; its
// radius, period and heights are ours: the paper gives only the flight duration).
class HelixPath final : public CirclePath {
 public:
  HelixPath(const Eigen::Vector2d& c, double radius_m, double period_s, double z0_m, double z1_m, double climb_s,
            double phase_rad)
      : CirclePath(c, radius_m, period_s, z0_m, phase_rad), z1_m_(z1_m), climb_s_(climb_s) {}
  PathState at(double t_s) const override {
    PathState st = CirclePath::at(t_s);
    if (t_s < climb_s_) {
      st.p_W.z() = z_m_ + (z1_m_ - z_m_) * t_s / climb_s_;
      st.v_W.z() = (z1_m_ - z_m_) / climb_s_;
    } else {
      st.p_W.z() = z1_m_;
    }
    return st;
  }
  double check_span_s() const override { return climb_s_ + period_s_; }

 private:
  double z1_m_, climb_s_;
};

// Lissajous 1:2 figure-eight: x = cx + Ax sin th, y = cy + Ay sin 2th, th = wt + phase.
class Figure8Path final : public Path {
 public:
  Figure8Path(const Eigen::Vector2d& c, double ax_m, double ay_m, double period_s, double z_m, double phase_rad)
      : c_(c), ax_(ax_m), ay_(ay_m), w_(2.0 * kPi / period_s), period_s_(period_s), z_m_(z_m), phase_(phase_rad) {}
  PathState at(double t_s) const override {
    const double th = w_ * t_s + phase_;
    PathState st;
    st.p_W = {c_.x() + ax_ * std::sin(th), c_.y() + ay_ * std::sin(2 * th), z_m_};
    st.v_W = {ax_ * w_ * std::cos(th), 2 * ay_ * w_ * std::cos(2 * th), 0.0};
    st.a_W = {-ax_ * w_ * w_ * std::sin(th), -4 * ay_ * w_ * w_ * std::sin(2 * th), 0.0};
    return st;
  }
  double duration_s() const override { return kInf; }
  double check_span_s() const override { return period_s_; }

 private:
  Eigen::Vector2d c_;
  double ax_, ay_, w_, period_s_, z_m_, phase_;
};

// Minimum-jerk spline through the waypoints (x, y, z and an unwrapped yaw axis).
class WaypointPath final : public Path {
 public:
  WaypointPath(const std::vector<double>& t_s, const Eigen::MatrixXd& xyzyaw, bool has_yaw)
      : spline_(t_s, xyzyaw), has_yaw_(has_yaw) {}
  PathState at(double t_s) const override {
    PathState st;
    for (int k = 0; k < 3; ++k) {
      const AxisState a = spline_.at(t_s, k);
      st.p_W(k) = a.p;
      st.v_W(k) = a.v;
      st.a_W(k) = a.a;
    }
    const AxisState y = spline_.at(t_s, 3);
    st.has_yaw = has_yaw_;
    st.yaw_rad = y.p;
    st.yaw_rate_rad_s = y.v;
    st.yaw_acc_rad_s2 = y.a;
    return st;
  }
  double duration_s() const override { return spline_.end_s(); }
  double check_span_s() const override { return spline_.end_s(); }

 private:
  MinJerkSpline spline_;
  bool has_yaw_;
};

enum class YawMode { kConstant, kTangent, kWaypoints };

std::shared_ptr<const Path> make_waypoint_path(const Params& p, YawMode mode) {
  if (p.waypoints.file.empty()) throw std::invalid_argument("waypoints.file: empty (give a .yaml or .csv path)");
  const WaypointList list = load_waypoints(p.waypoints.file);
  const std::vector<double> t =
      waypoint_times(list, p.waypoints.max_speed_mps, p.limits.max_accel_mps2, p.waypoints.min_segment_s);
  const auto n = static_cast<Eigen::Index>(list.points.size());
  Eigen::MatrixXd values(n, 4);
  for (Eigen::Index i = 0; i < n; ++i) values.block<1, 3>(i, 0) = list.points[static_cast<std::size_t>(i)].p_W.transpose();
  if (mode == YawMode::kWaypoints) {
    if (!list.timed)
      throw std::invalid_argument("yaw.mode=waypoints: " + p.waypoints.file +
                                  " has no yaw column (use rows t,x,y,z,yaw or yaw.mode=constant|tangent)");
    for (Eigen::Index i = 0; i < n; ++i) values(i, 3) = list.points[static_cast<std::size_t>(i)].yaw_rad;
  } else if (mode == YawMode::kTangent) {
    // Heading of the chords: outgoing at the first point, incoming at the last, the bisector between.
    std::vector<double> chord(static_cast<std::size_t>(n - 1), p.yaw.constant_rad);
    for (Eigen::Index i = 0; i + 1 < n; ++i) {
      const Eigen::Vector3d d = values.block<1, 3>(i + 1, 0).transpose() - values.block<1, 3>(i, 0).transpose();
      const double prev = i > 0 ? chord[static_cast<std::size_t>(i - 1)] : p.yaw.constant_rad;
      chord[static_cast<std::size_t>(i)] = d.head<2>().norm() > 1e-9 ? std::atan2(d.y(), d.x()) : prev;
    }
    for (Eigen::Index i = 0; i < n; ++i) {
      const double in = chord[static_cast<std::size_t>(std::max<Eigen::Index>(i - 1, 0))];
      const double out = chord[static_cast<std::size_t>(std::min<Eigen::Index>(i, n - 2))];
      values(i, 3) = in + 0.5 * wrap_pi(out - in);
    }
  } else {
    values.col(3).setConstant(p.yaw.constant_rad);
  }
  // Unwrap so the spline never turns the long way round.
  for (Eigen::Index i = 1; i < n; ++i) values(i, 3) = values(i - 1, 3) + wrap_pi(values(i, 3) - values(i - 1, 3));
  return std::make_shared<WaypointPath>(t, values, mode != YawMode::kConstant);
}

}  // namespace

struct Trajectory::Impl {
  std::string type;
  std::shared_ptr<const Path> base;
  YawMode yaw_mode = YawMode::kConstant;
  double yaw_constant_rad = 0.0;
  double ramp_s = 0.0;
  std::array<Quintic, 4> ramp;  // x, y, z, unwrapped yaw

  // The base curve with the yaw mode applied (yaw unwrapped; acceleration only for the ramp target).
  PathState base_at(double t_s) const {
    PathState s = base->at(t_s);
    if (yaw_mode == YawMode::kConstant || (!s.has_yaw && yaw_mode == YawMode::kWaypoints)) {
      s.yaw_rad = yaw_constant_rad;
      s.yaw_rate_rad_s = s.yaw_acc_rad_s2 = 0.0;
    } else if (!s.has_yaw) {  // tangent of an analytic curve
      const double vx = s.v_W.x(), vy = s.v_W.y(), v2 = vx * vx + vy * vy;
      if (v2 > kTangentMinSpeed_mps * kTangentMinSpeed_mps) {
        s.yaw_rad = std::atan2(vy, vx);
        s.yaw_rate_rad_s = (vx * s.a_W.y() - vy * s.a_W.x()) / v2;
      } else {
        s.yaw_rad = yaw_constant_rad;
        s.yaw_rate_rad_s = 0.0;
      }
    }
    s.has_yaw = true;
    return s;
  }
};

Trajectory Trajectory::from_params(const Params& p) {
  auto impl = std::make_shared<Impl>();
  impl->type = p.type;
  impl->yaw_constant_rad = p.yaw.constant_rad;
  if (p.yaw.mode == "constant") impl->yaw_mode = YawMode::kConstant;
  else if (p.yaw.mode == "tangent") impl->yaw_mode = YawMode::kTangent;
  else if (p.yaw.mode == "waypoints") impl->yaw_mode = YawMode::kWaypoints;
  else throw std::invalid_argument("yaw.mode=" + p.yaw.mode + ": unknown (constant | tangent | waypoints)");
  if (impl->yaw_mode == YawMode::kWaypoints && p.type != "waypoints")
    throw std::invalid_argument("yaw.mode=waypoints needs type=waypoints (got type=" + p.type + ")");

  const Eigen::Vector2d c = vec2(p.centre_xy_m, "centre_xy_m");
  const Eigen::Vector3d hover(c.x(), c.y(), p.altitude_m);
  if (p.type == "hover") impl->base = std::make_shared<HoverPath>(hover);
  else if (p.type == "step") impl->base = std::make_shared<StepPath>(hover, vec3(p.step.offset_m, "step.offset_m"), p.step.time_s);
  else if (p.type == "circle") impl->base = std::make_shared<CirclePath>(c, p.circle.radius_m, p.circle.period_s, p.altitude_m,
                                                                          p.phase_rad);
  else if (p.type == "helix")
    impl->base = std::make_shared<HelixPath>(c, p.helix.radius_m, p.helix.period_s, p.helix.z_start_m, p.helix.z_end_m,
                                             p.helix.duration_s, p.phase_rad);
  else if (p.type == "figure8")
    impl->base = std::make_shared<Figure8Path>(c, p.figure8.amplitude_x_m, p.figure8.amplitude_y_m, p.figure8.period_s,
                                               p.altitude_m, p.phase_rad);
  else if (p.type == "waypoints") impl->base = make_waypoint_path(p, impl->yaw_mode);
  else throw std::invalid_argument("type=" + p.type + ": unknown (hover | step | circle | helix | figure8 | waypoints)");

  // Ramp-in: min-jerk from the start point at rest to the base curve's full state at t = ramp.
  impl->ramp_s = p.ramp.duration_s;
  if (impl->ramp_s > 0.0) {
    const Eigen::Vector3d p0 = vec3(p.start.p_m, "start.p_m");
    PathState end = impl->base_at(impl->ramp_s);
    if (impl->yaw_mode == YawMode::kTangent && !impl->base->at(impl->ramp_s).has_yaw) {
      constexpr double h = 1e-4;  // [s] central difference of the analytic yaw rate
      end.yaw_acc_rad_s2 =
          (impl->base_at(impl->ramp_s + h).yaw_rate_rad_s - impl->base_at(impl->ramp_s - h).yaw_rate_rad_s) / (2 * h);
    }
    for (int k = 0; k < 3; ++k)
      impl->ramp[static_cast<std::size_t>(k)] = Quintic({p0(k), 0, 0}, {end.p_W(k), end.v_W(k), end.a_W(k)}, impl->ramp_s);
    const double yaw0 = p.start.yaw_rad;
    impl->ramp[3] = Quintic({yaw0, 0, 0}, {yaw0 + wrap_pi(end.yaw_rad - yaw0), end.yaw_rate_rad_s, end.yaw_acc_rad_s2},
                            impl->ramp_s);
  }
  Trajectory t;
  t.impl_ = std::move(impl);
  return t;
}

ReferenceSample Trajectory::sample(double t_s) const {
  const Impl& m = *impl_;
  ReferenceSample r;
  const double t = std::max(t_s, 0.0);
  r.t_ns = round_to_ns(t_s);
  if (t < m.ramp_s) {
    for (int k = 0; k < 3; ++k) {
      const AxisState a = m.ramp[static_cast<std::size_t>(k)].at(t);
      r.p_W(k) = a.p;
      r.v_W(k) = a.v;
      r.a_W(k) = a.a;
    }
    const AxisState y = m.ramp[3].at(t);
    r.yaw_rad = wrap_pi(y.p);
    r.yaw_rate_rad_s = y.v;
    return r;
  }
  const PathState s = m.base_at(t);
  r.p_W = s.p_W;
  r.v_W = s.v_W;
  r.a_W = s.a_W;
  r.yaw_rad = wrap_pi(s.yaw_rad);
  r.yaw_rate_rad_s = s.yaw_rate_rad_s;
  return r;
}

double Trajectory::duration_s() const {
  const double d = impl_->base->duration_s();
  return std::isfinite(d) ? std::max(d, impl_->ramp_s) : d;
}

double Trajectory::check_span_s() const {
  const double d = impl_->base->duration_s();
  const double span = impl_->base->check_span_s();
  return std::isfinite(d) ? std::max(span, impl_->ramp_s) : impl_->ramp_s + span;
}

double Trajectory::ramp_duration_s() const { return impl_->ramp_s; }
const std::string& Trajectory::type() const { return impl_->type; }

void fill_preview(const Trajectory& trajectory, TimeNs start_ns, TimeNs stamp_ns, double dt_s, int count,
                  ReferencePreview& out) {
  out.stamp_ns = stamp_ns;
  out.dt_s = dt_s;
  out.samples.resize(static_cast<std::size_t>(std::max(count, 0)));
  const TimeNs dt_ns = round_to_ns(dt_s);
  for (int k = 0; k < count; ++k) {
    const TimeNs t_ns = stamp_ns + k * dt_ns;
    ReferenceSample& s = out.samples[static_cast<std::size_t>(k)];
    s = trajectory.sample(ns_to_s(t_ns - start_ns));
    s.t_ns = t_ns;
  }
}

}  // namespace edgefly::reference
