// Clamp, then rate limit (so a spin-up from idle is itself rate limited).
#include "edgefly/command_relay/input_limiter.hpp"

#include <algorithm>
#include <cmath>

namespace edgefly::relay {
namespace {
double toward(double from, double to, double max_step) {
  return from + std::clamp(to - from, -max_step, max_step);
}
double finite_or(double v, double fallback) { return std::isfinite(v) ? v : fallback; }
}  // namespace

PlanStep InputLimiter::apply(const PlanStep& target, double dt_s) {
  const double dt = std::isfinite(dt_s) ? std::max(dt_s, 0.0) : 0.0;
  const InputLimits& L = limits_;
  PlanStep out;
  const double thrust = std::clamp(finite_or(target.thrust_mps2, last_.thrust_mps2), L.thrust_min_mps2, L.thrust_max_mps2);
  const double roll = std::clamp(finite_or(target.roll_rad, last_.roll_rad), -L.max_tilt_rad, L.max_tilt_rad);
  const double pitch = std::clamp(finite_or(target.pitch_rad, last_.pitch_rad), -L.max_tilt_rad, L.max_tilt_rad);
  out.thrust_mps2 = toward(last_.thrust_mps2, thrust, L.thrust_rate_mps3 * dt);
  out.roll_rad = toward(last_.roll_rad, roll, L.tilt_rate_rad_s * dt);
  out.pitch_rad = toward(last_.pitch_rad, pitch, L.tilt_rate_rad_s * dt);
  out.yaw_rate_rad_s = std::clamp(finite_or(target.yaw_rate_rad_s, 0.0), -L.max_yaw_rate_rad_s, L.max_yaw_rate_rad_s);
  last_ = out;
  return out;
}

void InputLimiter::reset() {
  last_ = PlanStep{};
  last_.thrust_mps2 = 0.0;
}

}  // namespace edgefly::relay
