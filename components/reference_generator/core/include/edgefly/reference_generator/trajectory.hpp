// The reference trajectory: a base curve (hover, step, circle, helix, figure-eight, waypoints) with a
// minimum-jerk ramp-in from the vehicle's start point at rest, and a yaw mode. sample(t) is a pure
// function of the time since start; fill_preview() turns it into the preview the MPC receives.
#pragma once

#include "edgefly/common/types.hpp"
#include "edgefly/reference_generator/reference_params.hpp"

#include <memory>
#include <string>

namespace edgefly::reference {

/// State of a base curve at one time (yaw only when the curve carries its own, i.e. waypoints).
struct PathState {
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d a_W = Eigen::Vector3d::Zero();
  bool has_yaw = false;
  double yaw_rad = 0.0;
  double yaw_rate_rad_s = 0.0;
  double yaw_acc_rad_s2 = 0.0;
};

/// A base curve parameterised by t_s >= 0 since its start.
class Path {
 public:
  virtual ~Path() = default;
  virtual PathState at(double t_s) const = 0;
  /// [s] length of the curve; infinity for periodic ones.
  virtual double duration_s() const = 0;
  /// [s] the span after which the curve only repeats itself or rests (what the limit checks sample).
  virtual double check_span_s() const = 0;
};

class Trajectory {
 public:
  /// Builds the configured trajectory; loads the waypoint file. Throws std::invalid_argument
  /// naming the key when the parameters cannot describe a trajectory (limits are validate()'s job).
  static Trajectory from_params(const Params& p);

  /// Reference at t_s seconds since the start (t < 0 holds the start point at rest). t_ns of the
  /// result is t_s in nanoseconds, relative; fill_preview() writes absolute times.
  ReferenceSample sample(double t_s) const;

  /// [s] when the reference comes to rest for good; infinity for periodic trajectories.
  double duration_s() const;
  /// [s] the span the limit checks sample: the ramp plus one period (or the whole finite curve).
  double check_span_s() const;
  double ramp_duration_s() const;
  const std::string& type() const;

 private:
  struct Impl;
  std::shared_ptr<const Impl> impl_;
};

/// Fills `out` with `count` samples spaced dt_s starting at stamp_ns (robot clock); start_ns is the
/// robot time of the trajectory's t = 0. Reuses out.samples' storage.
void fill_preview(const Trajectory& trajectory, TimeNs start_ns, TimeNs stamp_ns, double dt_s, int count,
                  ReferencePreview& out);

/// Nanoseconds of a duration in seconds, rounded (not truncated: 0.3 s is 300000000 ns).
inline TimeNs round_to_ns(double t_s) { return static_cast<TimeNs>(std::llround(t_s * 1e9)); }

}  // namespace edgefly::reference
