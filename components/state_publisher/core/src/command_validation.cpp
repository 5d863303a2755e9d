// Command admission: finite, thrust within what the rotors can give, tilt and yaw rate within limits.
#include "edgefly/state_publisher/command_validation.hpp"

#include <cmath>

namespace edgefly::vehicle {

const char* to_string(RejectReason reason) {
  switch (reason) {
    case RejectReason::kNone: return "none";
    case RejectReason::kNonFinite: return "non_finite";
    case RejectReason::kThrustOutOfRange: return "thrust_out_of_range";
    case RejectReason::kRollPitchOutOfRange: return "roll_pitch_out_of_range";
    case RejectReason::kYawRateOutOfRange: return "yaw_rate_out_of_range";
  }
  return "unknown";
}

void RejectCounters::count(RejectReason reason) {
  switch (reason) {
    case RejectReason::kNone: break;
    case RejectReason::kNonFinite: ++non_finite; break;
    case RejectReason::kThrustOutOfRange: ++thrust_out_of_range; break;
    case RejectReason::kRollPitchOutOfRange: ++roll_pitch_out_of_range; break;
    case RejectReason::kYawRateOutOfRange: ++yaw_rate_out_of_range; break;
  }
}

RejectReason check_command(const AttitudeThrustCommand& cmd, const CommandLimits& limits) {
  if (!std::isfinite(cmd.thrust_n) || !std::isfinite(cmd.roll_rad) || !std::isfinite(cmd.pitch_rad) ||
      !std::isfinite(cmd.yaw_rate_rad_s)) {
    return RejectReason::kNonFinite;
  }
  if (cmd.thrust_n < 0.0 || cmd.thrust_n > limits.max_thrust_n) return RejectReason::kThrustOutOfRange;
  if (std::abs(cmd.roll_rad) > limits.max_roll_pitch_rad || std::abs(cmd.pitch_rad) > limits.max_roll_pitch_rad) {
    return RejectReason::kRollPitchOutOfRange;
  }
  if (std::abs(cmd.yaw_rate_rad_s) > limits.max_yaw_rate_rad_s) return RejectReason::kYawRateOutOfRange;
  return RejectReason::kNone;
}

}  // namespace edgefly::vehicle
