// Configuration of the reference generator: one struct, declared once into a params::Table by bind().
// Defaults: the circle and helix the paper flies, with our numbers (radius 2 m, period 20 s, altitude
// 2 m, helix 1 -> 5 m over 80 s: the paper gives only the 80 s flight duration). validate() refuses anything the vehicle limits cannot fly, naming the key and the fix.
#pragma once

#include <string>
#include <vector>

namespace edgefly::params {
class Table;
}

namespace edgefly::reference {

struct Params {
  std::string type = "circle";                  // hover | step | circle | helix | figure8 | waypoints
  std::vector<double> centre_xy_m{0.0, 0.0};    // [m] world centre of hover/step/circle/helix/figure8
  double altitude_m = 2.0;                      // [m] world z of hover/step/circle/figure8
  double phase_rad = 0.0;                       // [rad] angle at t = 0 of circle/helix/figure8 (fleets)

  struct Circle {
    double radius_m = 2.0;
    double period_s = 20.0;                     // one revolution
  } circle;
  struct Helix {
    double radius_m = 2.0;
    double period_s = 20.0;
    double z_start_m = 1.0;                     // climb linearly from here ...
    double z_end_m = 5.0;                       // ... to here ...
    double duration_s = 80.0;                   // ... over this long, then keep circling at z_end
  } helix;
  struct Figure8 {
    double amplitude_x_m = 2.0;                 // x = A_x sin(w t)
    double amplitude_y_m = 1.0;                 // y = A_y sin(2 w t)
    double period_s = 20.0;
  } figure8;
  struct Step {
    std::vector<double> offset_m{1.0, 0.0, 0.0};  // [m] jump of the set point at time_s
    double time_s = 8.0;                        // [s] after the start (must be >= ramp.duration_s)
  } step;
  struct Waypoints {
    std::string file;                           // YAML or CSV: rows t,x,y,z,yaw or x,y,z
    double max_speed_mps = 1.0;                 // times of x,y,z rows come from this speed
    double min_segment_s = 0.5;                 // shortest segment (coincident points)
  } waypoints;
  struct Start {
    std::vector<double> p_m{0.0, 0.0, 1.0};     // [m] where the vehicle is (at rest) at t = 0
    double yaw_rad = 0.0;
  } start;
  struct Ramp {
    double duration_s = 5.0;                    // [s] min-jerk blend start -> trajectory(t = duration); 0 = none
  } ramp;
  struct Yaw {
    std::string mode = "constant";              // constant | tangent | waypoints (yaw column of the file)
    double constant_rad = 0.0;
  } yaw;
  struct Limits {
    double max_speed_mps = 5.0;                 // the vehicle's limits every trajectory must respect
    double max_accel_mps2 = 6.0;
  } limits;
  struct Preview {
    double duration_s = 1.5;                    // [s] must cover the MPC horizon N*dt (default 1 s)
    double dt_s = 0.01;                         // [s] spacing of preview samples
  } preview;
};

/// Declares every key of `p` (default = its current value, range, help) and the cross-field rules,
/// including validate() (limits and waypoint file).
void bind(params::Table& table, Params& p);

/// Every problem at once, each "key=value: why (fix)"; empty means the trajectory can be flown.
/// Checks finiteness and signs, cross-field rules, the waypoint file, and the sampled peak speed
/// and acceleration against limits.*.
std::vector<std::string> validate(const Params& p);

/// Number of preview samples covering preview.duration_s at preview.dt_s (both ends included).
int preview_count(const Params& p);

}  // namespace edgefly::reference
