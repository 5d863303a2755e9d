// Configuration of the command relay: validation thresholds, failsafe timing, vehicle input limits,
// fallback position-hold gains. One struct, declared once into a params::Table by bind().
#pragma once

#include <string>
#include <vector>

namespace edgefly::params {
class Table;
}

namespace edgefly::relay {

struct Params {
  // How a plan is played. timed: step k over [plan_start + k dt, ...) on the robot clock, so a plan
  // that arrives RTT after its start begins at step RTT/dt (the steps it missed are skipped: an
  // open-loop delay compensation of its own). on_arrival: step 0 when the plan arrives, step k k dt
  // later (nothing compensated; with the MPC's delay.compensation off, the "no compensation" ablation).
  std::string playback = "timed";
  struct Validation {
    double max_age_s = 0.2;            // refuse commands whose odometry is older (paper's mean RTT: 48 ms)
    double dt_min_s = 0.001;           // plan step spacing accepted
    double dt_max_s = 0.1;
    int max_plan_steps = 400;          // the IDL's sequence bound
    double early_tolerance_s = 0.0;    // accept plans starting up to this far in the future (step 0 held)
  } validation;
  struct Failsafe {
    double fresh_timeout_s = 0.05;     // a command accepted within this is "fresh" (5 MPC periods at 100 Hz)
    double coast_max_s = 0.5;          // longest open-loop playback of the buffered plan
    double fallback_timeout_s = 3.0;   // position hold this long, then land
    int recover_count = 3;             // consecutive fresh commands to return to NOMINAL
    bool land_recovery = true;         // may LAND return to NOMINAL (until disarmed)
  } failsafe;
  struct Vehicle {
    double mass_kg = 1.5;              // thrust_n = thrust_mps2 * mass_kg
    double thrust_min_mps2 = 2.0;      // keep motors spinning while armed
    double thrust_max_mps2 = 20.0;
    double max_tilt_rad = 0.6;         // per axis, roll and pitch
    double max_yaw_rate_rad_s = 1.5;
    double thrust_rate_mps3 = 40.0;    // max change of mass-normalised thrust per second
    double tilt_rate_rad_s = 3.0;      // max change of roll/pitch reference per second
  } vehicle;
  struct Fallback {
    double kp_xy = 2.0;                // [1/s^2] position-hold PD (critically damped near 1.4 rad/s)
    double kd_xy = 2.8;                // [1/s]
    double kp_z = 4.0;
    double kd_z = 4.0;
    double kp_yaw = 1.0;               // [1/s] yaw-rate per rad of heading error
    double max_accel_xy_mps2 = 3.0;    // horizontal acceleration the hold may ask for
    double max_hold_offset_m = 2.0;    // farther than this from the vehicle, hold where the vehicle is
  } fallback;
  struct Land {
    double rate_mps = 0.5;             // descent speed
    double landed_height_m = 0.2;      // DISARMED below this z ...
    double landed_speed_mps = 0.2;     // ... and slower than this
    double open_loop_thrust_ratio = 0.95;  // without odometry: level attitude, this fraction of hover thrust
  } land;
  struct Odometry {
    double max_age_s = 0.1;            // older odometry is not used by FALLBACK/LAND
  } odometry;
  struct Timing {
    int offset_window = 100;           // samples in the minimum-delay clock-offset filter (1 s at 100 Hz)
    // independent: the T_ttre / T_tter split is estimated (NTP-style, assumes a symmetric link) unless
    // the edge is on this host (same boot id: offset exactly 0). synchronized: the operator declares the
    // clocks synchronised (chrony, PTP): offset 0, the one-way times measured directly.
    std::string clocks = "independent";
  } timing;
};

/// Declares every key (default = the field's value, range, help) and the cross-field rules.
void bind(params::Table& table, Params& p);

/// Cross-field and finiteness rules, every problem at once ("key=value: why (fix)"); empty = valid.
std::vector<std::string> validate(const Params& p);

}  // namespace edgefly::relay
