// bind(): the reference generator's schema, declared once (defaults are the struct's values).
#include "edgefly/reference_generator/reference_params.hpp"

#include "edgefly/common/params.hpp"

namespace edgefly::reference {

void bind(params::Table& t, Params& p) {
  constexpr double kInf = params::Table::kInf;
  constexpr double kTiny = 1e-3;  // lower bound of sizes and periods: zero would divide by zero
  constexpr double kPi = 3.14159265358979323846;
  t.add("type", &p.type, "trajectory", {"hover", "step", "circle", "helix", "figure8", "waypoints"});
  t.add("centre_xy_m", &p.centre_xy_m, "[m] world x, y of the trajectory centre", 2);
  t.add("altitude_m", &p.altitude_m, "[m] world z of hover, step, circle and figure8", -kInf, kInf);
  t.add("phase_rad", &p.phase_rad,
        "[rad] angle at t = 0 of circle, helix and figure8 (theta = w t + phase): phase-shifted vehicles of a fleet",
        -2.0 * kPi, 2.0 * kPi);
  t.add("circle.radius_m", &p.circle.radius_m, "[m] circle radius", kTiny, kInf);
  t.add("circle.period_s", &p.circle.period_s, "[s] one revolution", kTiny, kInf);
  t.add("helix.radius_m", &p.helix.radius_m, "[m] helix radius", kTiny, kInf);
  t.add("helix.period_s", &p.helix.period_s, "[s] one revolution", kTiny, kInf);
  t.add("helix.z_start_m", &p.helix.z_start_m, "[m] world z at t = 0 of the climb");
  t.add("helix.z_end_m", &p.helix.z_end_m, "[m] world z reached at helix.duration_s, then held");
  t.add("helix.duration_s", &p.helix.duration_s, "[s] duration of the linear climb", kTiny, kInf);
  t.add("figure8.amplitude_x_m", &p.figure8.amplitude_x_m, "[m] x = A_x sin(w t)", kTiny, kInf);
  t.add("figure8.amplitude_y_m", &p.figure8.amplitude_y_m, "[m] y = A_y sin(2 w t)", kTiny, kInf);
  t.add("figure8.period_s", &p.figure8.period_s, "[s] one figure-eight", kTiny, kInf);
  t.add("step.offset_m", &p.step.offset_m, "[m] x, y, z jump of the set point", 3);
  t.add("step.time_s", &p.step.time_s, "[s] time of the step after the start (>= ramp.duration_s)", 0.0, kInf);
  t.add("waypoints.file", &p.waypoints.file, "YAML or CSV with rows t,x,y,z,yaw or x,y,z");
  t.add("waypoints.max_speed_mps", &p.waypoints.max_speed_mps, "[m/s] sets the times of x,y,z rows", kTiny, kInf);
  t.add("waypoints.min_segment_s", &p.waypoints.min_segment_s, "[s] shortest segment of x,y,z rows", kTiny, kInf);
  t.add("start.p_m", &p.start.p_m, "[m] vehicle position at rest at t = 0 (the node may use odometry)", 3);
  t.add("start.yaw_rad", &p.start.yaw_rad, "[rad] vehicle yaw at t = 0");
  t.add("ramp.duration_s", &p.ramp.duration_s, "[s] min-jerk ramp-in from the start point; 0 disables", 0.0, kInf);
  t.add("yaw.mode", &p.yaw.mode, "heading: constant, tangent to the path, or the waypoints' yaw column",
        {"constant", "tangent", "waypoints"});
  t.add("yaw.constant_rad", &p.yaw.constant_rad, "[rad] heading in constant mode (and at rest in tangent mode)");
  t.add("limits.max_speed_mps", &p.limits.max_speed_mps, "[m/s] vehicle speed limit the trajectory must respect", kTiny, kInf);
  t.add("limits.max_accel_mps2", &p.limits.max_accel_mps2, "[m/s^2] vehicle acceleration limit", kTiny, kInf);
  t.add("preview.duration_s", &p.preview.duration_s, "[s] preview length; must cover the MPC horizon N*dt", kTiny, kInf);
  t.add("preview.dt_s", &p.preview.dt_s, "[s] preview sample spacing", 1e-4, 1.0);
  t.rule([&p]() -> std::optional<std::string> {
    const auto errors = validate(p);
    if (errors.empty()) return std::nullopt;
    return params::join(errors);
  });
}

}  // namespace edgefly::reference
