// The last stage before the vehicle: every input is clamped to the vehicle limits, then rate limited
// from the previous output, whatever state produced it. Non-finite targets keep the previous value.
#pragma once

#include "edgefly/common/types.hpp"

namespace edgefly::relay {

struct InputLimits {
  double thrust_min_mps2 = 2.0;
  double thrust_max_mps2 = 20.0;
  double max_tilt_rad = 0.6;
  double max_yaw_rate_rad_s = 1.5;
  double thrust_rate_mps3 = 40.0;
  double tilt_rate_rad_s = 3.0;
};

class InputLimiter {
 public:
  explicit InputLimiter(const InputLimits& limits) : limits_(limits) { reset(); }

  /// Clamps `target`, then moves from the previous output by at most rate * dt_s (dt_s <= 0: no change).
  /// Yaw rate is clamped only (the attitude loop integrates it).
  PlanStep apply(const PlanStep& target, double dt_s);
  /// Back to motors idle: zero thrust, level. The next apply() ramps up from there.
  void reset();
  const PlanStep& last() const { return last_; }
  const InputLimits& limits() const { return limits_; }

 private:
  InputLimits limits_;
  PlanStep last_;
};

}  // namespace edgefly::relay
