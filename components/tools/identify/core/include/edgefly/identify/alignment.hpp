// Alignment of a recorded flight for identification: the commands, a zero-order hold on their own
// timestamps (shifted by the command delay), are averaged over each integration substep between two
// odometry samples, so that every odometry interval [t_k, t_k+1) carries the inputs the vehicle
// actually flew. Intervals that cannot be used (gap, not airborne, non-finite, no command yet,
// outside the time window) are marked invalid and counted by reason.
#pragma once

#include <edgefly/identify/recording.hpp>

#include <Eigen/Core>

#include <string>
#include <vector>

namespace edgefly::identify {

/// Measured channels that the fit predicts: v_W x, y, z, roll, pitch.
constexpr int kNy = 5;
using OutputVec = Eigen::Matrix<double, kNy, 1>;
enum : int { kYVx = 0, kYVy, kYVz, kYRoll, kYPitch };
extern const char* const kChannelNames[kNy];  // "vx_mps", ..., "pitch_rad"

struct AlignOptions {
  double integration_step_s = 0.01;  // [s] Euler substep (the MPC's dt_s: identify the model the MPC predicts with)
  double command_delay_s = 0.0;      // [s] a command stamped t acts from t + delay on
  double min_altitude_m = 0.3;       // [m] below this z the vehicle may touch the ground (not Eq. 1)
  double min_thrust_mps2 = 1.0;      // [m/s^2] lower commanded thrust: on the ground or motors idle
  double max_gap_s = 0.05;           // [s] odometry intervals longer than this are dropped
  double start_s = 0.0;              // [s] use data from this t_s on
  double end_s = 0.0;                // [s] ... up to this t_s (0 = to the end)
};

/// One Euler substep: length and the time-averaged command over it.
struct Substep {
  double h_s = 0.0;
  double thrust_mps2 = 0.0, roll_ref_rad = 0.0, pitch_ref_rad = 0.0;
};

/// The odometry interval from sample k to k+1.
struct Interval {
  int first_substep = 0, substeps = 0;  // into AlignedFlight::substeps
  double cos_yaw = 1.0, sin_yaw = 0.0;  // measured yaw at t_k (held over the interval, as in the MPC)
  bool valid = false;
};

/// Counts of dropped intervals, by reason (an interval counts under its first failing reason).
struct DropCounts {
  int outside_window = 0, non_finite = 0, gap = 0, no_command = 0, low_altitude = 0, low_thrust = 0;
  int total() const { return outside_window + non_finite + gap + no_command + low_altitude + low_thrust; }
};

struct AlignedFlight {
  std::vector<double> t_s;         // odometry times, size K
  std::vector<OutputVec> y;        // measured [v_W, roll, pitch] at t_s
  std::vector<Interval> intervals; // size K - 1
  std::vector<Substep> substeps;
  DropCounts dropped;
  int valid_intervals = 0;
};

/// Aligns commands onto odometry intervals. Throws InputError when there is no odometry or no command.
AlignedFlight align(const Recording& recording, const AlignOptions& options);

}  // namespace edgefly::identify
