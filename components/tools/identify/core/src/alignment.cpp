// Zero-order-hold alignment of commands onto odometry intervals (see alignment.hpp).
#include <edgefly/identify/alignment.hpp>

#include <algorithm>
#include <cmath>

namespace edgefly::identify {

const char* const kChannelNames[kNy] = {"vx_mps", "vy_mps", "vz_mps", "roll_rad", "pitch_rad"};

namespace {

bool finite(const OdometryRow& o) {
  bool ok = std::isfinite(o.t_s) && std::isfinite(o.roll_rad) && std::isfinite(o.pitch_rad) && std::isfinite(o.yaw_rad);
  for (int i = 0; i < 3; ++i) ok = ok && std::isfinite(o.p_W[i]) && std::isfinite(o.v_W[i]);
  return ok;
}

enum class Avg { kOk, kNoCommand, kNonFinite };

/// Time average of the zero-order-hold command signal over [a, b). The command i holds over
/// [t_i + delay, t_i+1 + delay); the last one holds on.
Avg average_command(const std::vector<CommandRow>& cmds, double delay_s, double a, double b, Substep* out) {
  // Last command that has started at or before a.
  auto it = std::upper_bound(cmds.begin(), cmds.end(), a - delay_s,
                             [](double t, const CommandRow& c) { return t < c.t_s; });
  if (it == cmds.begin()) return Avg::kNoCommand;
  std::size_t i = static_cast<std::size_t>(it - cmds.begin()) - 1;
  double thrust = 0.0, roll = 0.0, pitch = 0.0, t = a;
  while (t < b) {
    const double next = i + 1 < cmds.size() ? std::min(b, cmds[i + 1].t_s + delay_s) : b;
    const double w = next - t;
    const CommandRow& c = cmds[i];
    if (!std::isfinite(c.thrust_mps2) || !std::isfinite(c.roll_rad) || !std::isfinite(c.pitch_rad))
      return Avg::kNonFinite;
    thrust += w * c.thrust_mps2;
    roll += w * c.roll_rad;
    pitch += w * c.pitch_rad;
    t = next;
    if (i + 1 < cmds.size() && cmds[i + 1].t_s + delay_s <= t) ++i;
  }
  const double span = b - a;
  out->h_s = span;
  out->thrust_mps2 = thrust / span;
  out->roll_ref_rad = roll / span;
  out->pitch_ref_rad = pitch / span;
  return Avg::kOk;
}

}  // namespace

AlignedFlight align(const Recording& rec, const AlignOptions& opt) {
  if (rec.odometry.size() < 2)
    throw InputError(rec.source + ": odometry.csv has " + std::to_string(rec.odometry.size()) +
                     " rows; need at least 2");
  if (rec.commands.empty()) throw InputError(rec.source + ": attitude_command.csv has no rows");
  if (!(opt.integration_step_s > 0.0))
    throw InputError("integration_step_s: " + std::to_string(opt.integration_step_s) + " must be > 0");

  AlignedFlight f;
  const std::size_t n = rec.odometry.size();
  f.t_s.reserve(n);
  f.y.reserve(n);
  for (const auto& o : rec.odometry) {
    f.t_s.push_back(o.t_s);
    OutputVec y;
    y << o.v_W[0], o.v_W[1], o.v_W[2], o.roll_rad, o.pitch_rad;
    f.y.push_back(y);
  }
  f.intervals.resize(n - 1);
  for (std::size_t k = 0; k + 1 < n; ++k) {
    const OdometryRow& a = rec.odometry[k];
    const OdometryRow& b = rec.odometry[k + 1];
    Interval& iv = f.intervals[k];
    iv.cos_yaw = std::cos(a.yaw_rad);
    iv.sin_yaw = std::sin(a.yaw_rad);
    iv.first_substep = static_cast<int>(f.substeps.size());
    const double dt = b.t_s - a.t_s;
    if (a.t_s < opt.start_s || (opt.end_s > 0.0 && b.t_s > opt.end_s)) {
      ++f.dropped.outside_window;
      continue;
    }
    if (!finite(a) || !finite(b)) {
      ++f.dropped.non_finite;
      continue;
    }
    if (!(dt > 0.0) || dt > opt.max_gap_s) {
      ++f.dropped.gap;
      continue;
    }
    if (a.p_W[2] < opt.min_altitude_m || b.p_W[2] < opt.min_altitude_m) {
      ++f.dropped.low_altitude;
      continue;
    }
    const int m = std::max(1, static_cast<int>(std::lround(dt / opt.integration_step_s)));
    const double h = dt / m;
    Avg status = Avg::kOk;
    bool low_thrust = false;
    for (int s = 0; s < m && status == Avg::kOk; ++s) {
      Substep sub;
      // The last substep ends exactly at t_k+1 (no rounding drift across the interval).
      const double t0 = a.t_s + s * h, t1 = s + 1 == m ? b.t_s : a.t_s + (s + 1) * h;
      status = average_command(rec.commands, opt.command_delay_s, t0, t1, &sub);
      low_thrust = low_thrust || sub.thrust_mps2 < opt.min_thrust_mps2;
      f.substeps.push_back(sub);
    }
    if (status != Avg::kOk || low_thrust) {
      f.substeps.resize(static_cast<std::size_t>(iv.first_substep));
      if (status == Avg::kNoCommand) ++f.dropped.no_command;
      else if (status == Avg::kNonFinite) ++f.dropped.non_finite;
      else ++f.dropped.low_thrust;
      continue;
    }
    iv.substeps = m;
    iv.valid = true;
    ++f.valid_intervals;
  }
  return f;
}

}  // namespace edgefly::identify
