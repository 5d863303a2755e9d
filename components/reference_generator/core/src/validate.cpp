// validate(): parameter sanity and the flyability check. Peaks are sampled from the analytic
// velocity and acceleration; a violation names the key to change and, found by bisection on that
// key, the value that makes the trajectory fit the vehicle limits.
#include "edgefly/reference_generator/reference_params.hpp"
#include "edgefly/reference_generator/trajectory.hpp"
#include "edgefly/reference_generator/waypoints.hpp"

#include <cmath>
#include <cstdio>
#include <functional>
#include <optional>
#include <stdexcept>

namespace edgefly::reference {
namespace {

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

// Rounds to 3 significant digits, away from the infeasible side.
double round_sig3(double v, bool up) {
  if (!(v > 0.0) || !std::isfinite(v)) return v;
  const double scale = std::pow(10.0, std::floor(std::log10(v)) - 2.0);
  return (up ? std::ceil(v / scale - 1e-9) : std::floor(v / scale + 1e-9)) * scale;
}

struct Peaks {
  double speed_mps = 0.0, accel_mps2 = 0.0;
  double t_speed_s = 0.0, t_accel_s = 0.0;
};

Peaks sample_peaks(const Trajectory& tr, double t0_s, double t1_s) {
  Peaks pk;
  const double span = t1_s - t0_s;
  if (!(span > 0.0)) return pk;
  // 10 ms is finer than any feature a flyable trajectory has; at least 2000 samples per span.
  const double dt = std::min(0.01, span / 2000.0);
  const auto n = static_cast<long>(std::ceil(span / dt));
  for (long i = 0; i <= n; ++i) {
    const double t = std::min(t0_s + static_cast<double>(i) * dt, t1_s);
    const ReferenceSample s = tr.sample(t);
    const double v = s.v_W.norm(), a = s.a_W.norm();
    if (v > pk.speed_mps) pk.speed_mps = v, pk.t_speed_s = t;
    if (a > pk.accel_mps2) pk.accel_mps2 = a, pk.t_accel_s = t;
  }
  return pk;
}

bool within(const Peaks& pk, const Params& p) {
  constexpr double kTol = 1e-9;  // relative: sampled peaks equal to the limit are fine
  return pk.speed_mps <= p.limits.max_speed_mps * (1 + kTol) && pk.accel_mps2 <= p.limits.max_accel_mps2 * (1 + kTol);
}

// Base curve peaks (after the ramp) and ramp peaks of a parameter set; nullopt if it cannot be built.
std::optional<std::pair<Peaks, Peaks>> peaks_of(const Params& p) {
  try {
    const Trajectory tr = Trajectory::from_params(p);
    const double ramp = tr.ramp_duration_s();
    return std::make_pair(sample_peaks(tr, ramp, tr.check_span_s()), sample_peaks(tr, 0.0, ramp));
  } catch (const std::invalid_argument&) {
    return std::nullopt;
  }
}

// Smallest (grow = true) or largest value of a key that makes `ok` hold, to 3 digits; nullopt if none.
std::optional<double> search(double value, bool grow, const std::function<bool(double)>& ok) {
  double bad = value, good = value;
  bool found = false;
  for (int i = 0; i < 12 && !found; ++i) {
    good = grow ? good * 2.0 : good * 0.5;
    found = ok(good);
    if (!found) bad = good;
  }
  if (!found) return std::nullopt;
  for (int i = 0; i < 30; ++i) {
    const double mid = 0.5 * (bad + good);
    (ok(mid) ? good : bad) = mid;
  }
  return round_sig3(good, grow);
}

void report(std::vector<std::string>& errors, const std::string& subject, const Peaks& pk, const Params& p,
            const std::string& fix, bool show_time) {
  const std::string at_speed = show_time ? " at t=" + num(pk.t_speed_s) + " s" : "";
  const std::string at_accel = show_time ? " at t=" + num(pk.t_accel_s) + " s" : "";
  if (pk.speed_mps > p.limits.max_speed_mps * (1 + 1e-9))
    errors.push_back(subject + ": peak speed " + num(pk.speed_mps) + " m/s" + at_speed + " exceeds limits.max_speed_mps=" +
                     num(p.limits.max_speed_mps) + " (" + fix + ")");
  if (pk.accel_mps2 > p.limits.max_accel_mps2 * (1 + 1e-9))
    errors.push_back(subject + ": peak acceleration " + num(pk.accel_mps2) + " m/s^2" + at_accel +
                     " exceeds limits.max_accel_mps2=" + num(p.limits.max_accel_mps2) + " (" + fix + ")");
}

void check_positive(std::vector<std::string>& e, const std::string& key, double v) {
  if (!std::isfinite(v) || !(v > 0.0)) e.push_back(key + "=" + num(v) + ": must be finite and > 0");
}
void check_finite(std::vector<std::string>& e, const std::string& key, double v) {
  if (!std::isfinite(v)) e.push_back(key + "=" + num(v) + ": must be finite");
}
void check_vector(std::vector<std::string>& e, const std::string& key, const std::vector<double>& v, std::size_t n) {
  if (v.size() != n) e.push_back(key + ": has " + std::to_string(v.size()) + " values, expected " + std::to_string(n));
  for (std::size_t i = 0; i < v.size(); ++i)
    if (!std::isfinite(v[i])) e.push_back(key + "[" + std::to_string(i) + "]=" + num(v[i]) + ": must be finite");
}

}  // namespace

std::vector<std::string> validate(const Params& p) {
  std::vector<std::string> e;
  // ---- 1. numbers: finite, and sizes / durations positive (independent of the Table's ranges)
  check_vector(e, "centre_xy_m", p.centre_xy_m, 2);
  check_vector(e, "start.p_m", p.start.p_m, 3);
  check_vector(e, "step.offset_m", p.step.offset_m, 3);
  for (const auto& [key, v] : std::vector<std::pair<std::string, double>>{
           {"altitude_m", p.altitude_m}, {"helix.z_start_m", p.helix.z_start_m}, {"helix.z_end_m", p.helix.z_end_m},
           {"start.yaw_rad", p.start.yaw_rad}, {"yaw.constant_rad", p.yaw.constant_rad}, {"step.time_s", p.step.time_s}})
    check_finite(e, key, v);
  for (const auto& [key, v] : std::vector<std::pair<std::string, double>>{
           {"circle.radius_m", p.circle.radius_m}, {"circle.period_s", p.circle.period_s},
           {"helix.radius_m", p.helix.radius_m}, {"helix.period_s", p.helix.period_s},
           {"helix.duration_s", p.helix.duration_s}, {"figure8.amplitude_x_m", p.figure8.amplitude_x_m},
           {"figure8.amplitude_y_m", p.figure8.amplitude_y_m}, {"figure8.period_s", p.figure8.period_s},
           {"waypoints.max_speed_mps", p.waypoints.max_speed_mps}, {"waypoints.min_segment_s", p.waypoints.min_segment_s},
           {"limits.max_speed_mps", p.limits.max_speed_mps}, {"limits.max_accel_mps2", p.limits.max_accel_mps2},
           {"preview.duration_s", p.preview.duration_s}, {"preview.dt_s", p.preview.dt_s}})
    check_positive(e, key, v);
  if (!std::isfinite(p.ramp.duration_s) || p.ramp.duration_s < 0.0)
    e.push_back("ramp.duration_s=" + num(p.ramp.duration_s) + ": must be finite and >= 0 (0 disables the ramp-in)");
  // ---- 2. cross-field rules
  if (p.type == "step" && p.step.time_s < p.ramp.duration_s)
    e.push_back("step.time_s=" + num(p.step.time_s) + ": the step comes before the ramp-in ends at ramp.duration_s=" +
                num(p.ramp.duration_s) + " (set step.time_s >= ramp.duration_s)");
  if (std::isfinite(p.preview.dt_s) && std::isfinite(p.preview.duration_s) && p.preview.duration_s < p.preview.dt_s)
    e.push_back("preview.duration_s=" + num(p.preview.duration_s) + ": shorter than preview.dt_s=" + num(p.preview.dt_s));
  if (!e.empty()) return e;  // the limit checks below need sane numbers

  // ---- 3. build it (type, yaw mode, waypoint file)
  std::optional<Trajectory> tr;
  try {
    tr = Trajectory::from_params(p);
  } catch (const std::invalid_argument& ex) {
    e.push_back(ex.what());
    return e;
  }
  // ---- 4. vehicle limits: the base curve after the ramp, then the ramp-in itself
  const double ramp = tr->ramp_duration_s();
  const Peaks base = sample_peaks(*tr, ramp, tr->check_span_s());
  if (!within(base, p)) {
    std::string key;
    double* field = nullptr;
    Params q = p;
    if (p.type == "circle") key = "circle.period_s", field = &q.circle.period_s;
    else if (p.type == "helix") key = "helix.period_s", field = &q.helix.period_s;
    else if (p.type == "figure8") key = "figure8.period_s", field = &q.figure8.period_s;
    else if (p.type == "waypoints" && !load_waypoints(p.waypoints.file).timed)
      key = "waypoints.max_speed_mps", field = &q.waypoints.max_speed_mps;
    std::string fix;
    std::string subject = key.empty() ? "waypoints.file=" + p.waypoints.file : key + "=" + num(*field);
    if (field != nullptr) {
      const bool grow = key != "waypoints.max_speed_mps";
      const auto best = search(*field, grow, [&](double v) {
        *field = v;
        const auto pk = peaks_of(q);
        return pk && within(pk->first, q);
      });
      fix = best ? std::string(grow ? "increase " : "decrease ") + key + " to " + (grow ? ">= " : "<= ") + num(*best)
                 : std::string(grow ? "increase " : "decrease ") + key;
      if (!best && p.type == "helix") fix += " or helix.duration_s";
    } else {
      // Timed waypoints: stretching every time by k divides speed by k and acceleration by k^2.
      const double k = std::max(base.speed_mps / p.limits.max_speed_mps, std::sqrt(base.accel_mps2 / p.limits.max_accel_mps2));
      fix = "stretch the times in the file by a factor >= " + num(round_sig3(k, true));
    }
    report(e, subject, base, p, fix, key.empty() || p.type == "waypoints");
  }
  if (ramp > 0.0 && within(base, p)) {  // a ramp into an unflyable curve cannot be fixed by the ramp
    const Peaks pk = sample_peaks(*tr, 0.0, ramp);
    if (!within(pk, p)) {
      Params q = p;
      const auto best = search(p.ramp.duration_s, true, [&](double v) {
        q.ramp.duration_s = v;
        if (q.type == "step") q.step.time_s = std::max(q.step.time_s, v);
        const auto r = peaks_of(q);
        return r && within(r->second, q);
      });
      report(e, "ramp.duration_s=" + num(p.ramp.duration_s), pk, p,
             best ? "increase ramp.duration_s to >= " + num(*best) + " or start closer to the trajectory"
                  : "increase ramp.duration_s or start closer to the trajectory",
             true);
    }
  }
  return e;
}

int preview_count(const Params& p) {
  return static_cast<int>(std::ceil(p.preview.duration_s / p.preview.dt_s - 1e-9)) + 1;
}

}  // namespace edgefly::reference
