// bind() and validate() of the relay's configuration: one schema, every error at once.
#include "edgefly/command_relay/relay_params.hpp"

#include "edgefly/common/params.hpp"

#include <cmath>
#include <cstdio>
#include <utility>

namespace edgefly::relay {
namespace {
std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}
}  // namespace

void bind(params::Table& t, Params& p) {
  constexpr double kInf = params::Table::kInf;
  t.add("playback", &p.playback,
        "timed: play step k at plan_start + k dt (steps missed in transit are skipped); on_arrival: step 0 on "
        "arrival (no compensation at all)",
        {"timed", "on_arrival"});
  auto& v = p.validation;
  t.add("validation.max_age_s", &v.max_age_s, "[s] refuse commands whose odometry stamp is older (robot clock)", 1e-3, 10.0);
  t.add("validation.dt_min_s", &v.dt_min_s, "[s] smallest plan step spacing accepted", 1e-5, 1.0);
  t.add("validation.dt_max_s", &v.dt_max_s, "[s] largest plan step spacing accepted", 1e-5, 1.0);
  t.add("validation.max_plan_steps", &v.max_plan_steps, "longest plan accepted (IDL bound 400)", 1, 400);
  t.add("validation.early_tolerance_s", &v.early_tolerance_s,
        "[s] accept plans whose start is up to this far ahead of now (step 0 is held until then)", 0.0, 1.0);
  auto& f = p.failsafe;
  t.add("failsafe.fresh_timeout_s", &f.fresh_timeout_s, "[s] a command accepted within this is fresh", 1e-3, 10.0);
  t.add("failsafe.coast_max_s", &f.coast_max_s, "[s] longest playback of the buffered plan without fresh commands", 0.0, 10.0);
  t.add("failsafe.fallback_timeout_s", &f.fallback_timeout_s, "[s] position hold this long, then land", 0.0, 3600.0);
  t.add("failsafe.recover_count", &f.recover_count, "consecutive fresh commands to return to NOMINAL", 1, 1000);
  t.add("failsafe.land_recovery", &f.land_recovery, "whether LAND may return to NOMINAL before disarming");
  auto& ve = p.vehicle;
  t.add("vehicle.mass_kg", &ve.mass_kg, "[kg] thrust_n = thrust_mps2 * mass_kg", 1e-3, 1e4);
  t.add("vehicle.thrust_min_mps2", &ve.thrust_min_mps2, "[m/s^2] lowest mass-normalised thrust while armed", 0.0, kInf);
  t.add("vehicle.thrust_max_mps2", &ve.thrust_max_mps2, "[m/s^2] highest mass-normalised thrust", 0.0, kInf);
  t.add("vehicle.max_tilt_rad", &ve.max_tilt_rad, "[rad] roll and pitch limit, each", 1e-3, 1.5);
  t.add("vehicle.max_yaw_rate_rad_s", &ve.max_yaw_rate_rad_s, "[rad/s] yaw-rate limit", 0.0, 20.0);
  t.add("vehicle.thrust_rate_mps3", &ve.thrust_rate_mps3, "[m/s^3] thrust slew-rate limit", 1e-3, kInf);
  t.add("vehicle.tilt_rate_rad_s", &ve.tilt_rate_rad_s, "[rad/s] roll/pitch reference slew-rate limit", 1e-3, kInf);
  auto& fb = p.fallback;
  t.add("fallback.kp_xy", &fb.kp_xy, "[1/s^2] position-hold proportional gain, x and y", 0.0, 100.0);
  t.add("fallback.kd_xy", &fb.kd_xy, "[1/s] position-hold derivative gain, x and y", 0.0, 100.0);
  t.add("fallback.kp_z", &fb.kp_z, "[1/s^2] position-hold proportional gain, z", 0.0, 100.0);
  t.add("fallback.kd_z", &fb.kd_z, "[1/s] position-hold derivative gain, z", 0.0, 100.0);
  t.add("fallback.kp_yaw", &fb.kp_yaw, "[1/s] yaw rate per radian of heading error", 0.0, 100.0);
  t.add("fallback.max_accel_xy_mps2", &fb.max_accel_xy_mps2, "[m/s^2] horizontal acceleration the hold may ask", 0.0, 50.0);
  t.add("fallback.max_hold_offset_m", &fb.max_hold_offset_m,
        "[m] hold the last reference point if within this of the vehicle, else the vehicle's position", 0.0, kInf);
  auto& l = p.land;
  t.add("land.rate_mps", &l.rate_mps, "[m/s] descent speed in LAND", 0.01, 5.0);
  t.add("land.landed_height_m", &l.landed_height_m, "[m] DISARMED below this world z ...", -kInf, kInf);
  t.add("land.landed_speed_mps", &l.landed_speed_mps, "[m/s] ... and slower than this", 0.0, kInf);
  t.add("land.open_loop_thrust_ratio", &l.open_loop_thrust_ratio,
        "fraction of hover thrust in LAND without odometry (level attitude)", 0.5, 1.0);
  t.add("odometry.max_age_s", &p.odometry.max_age_s, "[s] older odometry is not used by FALLBACK/LAND", 1e-3, 10.0);
  t.add("timing.offset_window", &p.timing.offset_window, "samples of the minimum-delay clock-offset filter", 1, 100000);
  t.add("timing.clocks", &p.timing.clocks,
        "robot and edge clocks: independent (default; the T_ttre/T_tter split is estimated, assumes a symmetric "
        "link, except with the edge on this host, detected by boot id: exact) or synchronized (chrony/PTP across "
        "hosts: the one-way times are measured directly)",
        {"independent", "synchronized"});
  t.rule([&p]() -> std::optional<std::string> {
    const auto errors = validate(p);
    if (errors.empty()) return std::nullopt;
    return params::join(errors);
  });
}

std::vector<std::string> validate(const Params& p) {
  std::vector<std::string> e;
  if (p.playback != "timed" && p.playback != "on_arrival")
    e.push_back("playback=" + p.playback + ": must be timed or on_arrival");
  const std::vector<std::pair<const char*, double>> positive{
      {"validation.max_age_s", p.validation.max_age_s}, {"validation.dt_min_s", p.validation.dt_min_s},
      {"validation.dt_max_s", p.validation.dt_max_s}, {"failsafe.fresh_timeout_s", p.failsafe.fresh_timeout_s},
      {"vehicle.mass_kg", p.vehicle.mass_kg}, {"vehicle.thrust_max_mps2", p.vehicle.thrust_max_mps2},
      {"vehicle.max_tilt_rad", p.vehicle.max_tilt_rad}, {"vehicle.thrust_rate_mps3", p.vehicle.thrust_rate_mps3},
      {"vehicle.tilt_rate_rad_s", p.vehicle.tilt_rate_rad_s}, {"land.rate_mps", p.land.rate_mps},
      {"odometry.max_age_s", p.odometry.max_age_s}};
  for (const auto& [key, v] : positive)
    if (!std::isfinite(v) || !(v > 0.0)) e.push_back(std::string(key) + "=" + num(v) + ": must be finite and > 0");
  const std::vector<std::pair<const char*, double>> non_negative{
      {"validation.early_tolerance_s", p.validation.early_tolerance_s}, {"failsafe.coast_max_s", p.failsafe.coast_max_s},
      {"failsafe.fallback_timeout_s", p.failsafe.fallback_timeout_s}, {"vehicle.thrust_min_mps2", p.vehicle.thrust_min_mps2},
      {"vehicle.max_yaw_rate_rad_s", p.vehicle.max_yaw_rate_rad_s}, {"fallback.kp_xy", p.fallback.kp_xy},
      {"fallback.kd_xy", p.fallback.kd_xy}, {"fallback.kp_z", p.fallback.kp_z}, {"fallback.kd_z", p.fallback.kd_z},
      {"fallback.kp_yaw", p.fallback.kp_yaw}, {"fallback.max_accel_xy_mps2", p.fallback.max_accel_xy_mps2},
      {"fallback.max_hold_offset_m", p.fallback.max_hold_offset_m}, {"land.landed_speed_mps", p.land.landed_speed_mps},
      {"land.open_loop_thrust_ratio", p.land.open_loop_thrust_ratio}};
  for (const auto& [key, v] : non_negative)
    if (!std::isfinite(v) || v < 0.0) e.push_back(std::string(key) + "=" + num(v) + ": must be finite and >= 0");
  if (!std::isfinite(p.land.landed_height_m)) e.push_back("land.landed_height_m=" + num(p.land.landed_height_m) + ": must be finite");
  if (p.validation.max_plan_steps < 1 || p.validation.max_plan_steps > 400)
    e.push_back("validation.max_plan_steps=" + std::to_string(p.validation.max_plan_steps) + ": outside [1, 400] (the IDL bound)");
  if (p.failsafe.recover_count < 1)
    e.push_back("failsafe.recover_count=" + std::to_string(p.failsafe.recover_count) + ": must be >= 1");
  if (p.timing.clocks != "independent" && p.timing.clocks != "synchronized")
    e.push_back("timing.clocks=" + p.timing.clocks + ": must be independent or synchronized");
  if (p.timing.offset_window < 1)
    e.push_back("timing.offset_window=" + std::to_string(p.timing.offset_window) + ": must be >= 1");
  if (!e.empty()) return e;
  // Cross-field rules.
  if (p.validation.dt_min_s > p.validation.dt_max_s)
    e.push_back("validation.dt_min_s=" + num(p.validation.dt_min_s) + ": above validation.dt_max_s=" + num(p.validation.dt_max_s));
  if (p.vehicle.thrust_min_mps2 >= p.vehicle.thrust_max_mps2)
    e.push_back("vehicle.thrust_min_mps2=" + num(p.vehicle.thrust_min_mps2) + ": must be below vehicle.thrust_max_mps2=" +
                num(p.vehicle.thrust_max_mps2));
  // The hold and the landing need hover thrust and some margin to decelerate.
  if (p.vehicle.thrust_max_mps2 <= 9.80665 || p.vehicle.thrust_min_mps2 >= 9.80665)
    e.push_back("vehicle.thrust_min_mps2/thrust_max_mps2=[" + num(p.vehicle.thrust_min_mps2) + ", " +
                num(p.vehicle.thrust_max_mps2) + "]: must contain hover (9.81 m/s^2) with margin");
  if (p.failsafe.fresh_timeout_s > p.validation.max_age_s)
    e.push_back("failsafe.fresh_timeout_s=" + num(p.failsafe.fresh_timeout_s) + ": above validation.max_age_s=" +
                num(p.validation.max_age_s) + " (a command cannot stay fresh longer than it stays valid)");
  return e;
}

}  // namespace edgefly::relay
