// Minimum-jerk curves: one quintic between two (p, v, a) states, and a spline through knots whose
// interior velocities and accelerations minimise the total squared jerk. Both are used for the
// ramp-in from the vehicle's start point and for waypoint lists (C2 at every joint by construction).
#pragma once

#include <Eigen/Core>

#include <array>
#include <vector>

namespace edgefly::reference {

/// Position, velocity and acceleration of one axis.
struct AxisState {
  double p = 0.0;
  double v = 0.0;
  double a = 0.0;
};

/// The quintic on [0, T] that meets (p, v, a) at both ends (the minimum-jerk curve between them).
class Quintic {
 public:
  Quintic() = default;
  Quintic(const AxisState& s0, const AxisState& s1, double duration_s);

  /// State at t_s in [0, T]; t is clamped to the interval.
  AxisState at(double t_s) const;
  /// [unit/s^3] third derivative at t_s.
  double jerk(double t_s) const;
  double duration_s() const { return duration_s_; }

  /// Maps the boundary vector b = [p0 v0 a0 p1 v1 a1] to the coefficients c (x(t) = sum c_i t^i).
  static Eigen::Matrix<double, 6, 6> coefficient_map(double duration_s);
  /// The 6x6 matrix M with  integral_0^T jerk(t)^2 dt = b^T M b.
  static Eigen::Matrix<double, 6, 6> jerk_cost(double duration_s);

 private:
  std::array<double, 6> c_{};
  double duration_s_ = 0.0;
};

/// A multi-axis spline through knots (t_i, x_i) that starts and ends at rest. Interior velocities and
/// accelerations are the ones that minimise the integral of squared jerk, so position, velocity and
/// acceleration are continuous at every joint.
class MinJerkSpline {
 public:
  MinJerkSpline() = default;
  /// knots_s: n >= 2 strictly increasing times; values: n rows, one column per axis.
  /// Throws std::invalid_argument on bad sizes or non-increasing times.
  MinJerkSpline(const std::vector<double>& knots_s, const Eigen::MatrixXd& values);

  /// State of `axis` at t_s; before the first knot / after the last it holds the end at rest.
  AxisState at(double t_s, int axis) const;
  int axes() const { return static_cast<int>(segments_.size()); }
  double start_s() const { return knots_s_.front(); }
  double end_s() const { return knots_s_.back(); }
  const std::vector<double>& knots_s() const { return knots_s_; }

 private:
  std::vector<double> knots_s_;
  std::vector<std::vector<Quintic>> segments_;  // [axis][segment]
};

}  // namespace edgefly::reference
