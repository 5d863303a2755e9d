// Checks of incoming attitude/thrust commands before they reach the flight controller: a command
// with NaN/Inf or outside the vehicle's limits is dropped (the last valid one stays in force) and
// counted by reason, so a bad MPC output can never reach the simulated motors.
#pragma once

#include "edgefly/common/types.hpp"

#include <cstdint>

namespace edgefly::vehicle {

struct CommandLimits {
  double max_thrust_n = 0.0;           // [N] all rotors at max speed (from the URDF)
  double max_roll_pitch_rad = 0.6;     // [rad] |roll|, |pitch| accepted
  double max_yaw_rate_rad_s = 3.0;     // [rad/s] |yaw_rate| accepted
};

/// Why a command was dropped; one reason per command, checked in this order.
enum class RejectReason { kNone, kNonFinite, kThrustOutOfRange, kRollPitchOutOfRange, kYawRateOutOfRange };

const char* to_string(RejectReason reason);

/// Dropped-command counts by reason (exported as metrics by the node).
struct RejectCounters {
  std::uint64_t non_finite = 0;              // any field NaN or Inf
  std::uint64_t thrust_out_of_range = 0;     // thrust_n outside [0, max_thrust_n]
  std::uint64_t roll_pitch_out_of_range = 0; // |roll| or |pitch| > max_roll_pitch_rad
  std::uint64_t yaw_rate_out_of_range = 0;   // |yaw_rate| > max_yaw_rate_rad_s

  std::uint64_t total() const { return non_finite + thrust_out_of_range + roll_pitch_out_of_range + yaw_rate_out_of_range; }
  void count(RejectReason reason);
};

/// kNone when `cmd` may be flown.
RejectReason check_command(const AttitudeThrustCommand& cmd, const CommandLimits& limits);

}  // namespace edgefly::vehicle
