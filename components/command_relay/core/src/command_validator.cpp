// The five rejection reasons of the relay (counted in RelayStatus).
#include "edgefly/command_relay/command_validator.hpp"

#include <cmath>

namespace edgefly::relay {

const char* to_string(RejectReason r) {
  switch (r) {
    case RejectReason::kStale: return "stale";
    case RejectReason::kOrder: return "order";
    case RejectReason::kNonFinite: return "nonfinite";
    case RejectReason::kRange: return "range";
    case RejectReason::kCoverage: return "coverage";
  }
  return "?";
}

namespace {
Verdict reject(RejectReason r, std::string detail) { return Verdict{r, std::move(detail)}; }
std::string num(double v) { return std::to_string(v); }
}  // namespace

bool CommandValidator::covers(TimeNs plan_start_ns, TimeNs dt_ns, std::size_t steps, TimeNs now_ns) const {
  return now_ns >= plan_start_ns - limits_.early_tolerance_ns &&
         now_ns < plan_start_ns + static_cast<TimeNs>(steps) * dt_ns;
}

Verdict CommandValidator::check(const MpcCommand& c, TimeNs now_ns) const {
  // Built only for a rejection: an accepted command allocates nothing here.
  const auto who = [&c] { return c.controller_id + "#" + std::to_string(c.seq); };
  // 1. non-finite anywhere the relay uses (cost may be NaN: "unknown")
  if (!std::isfinite(c.dt_s) || !std::isfinite(c.delay_compensation_s))
    return reject(RejectReason::kNonFinite, who() + ": dt_s or delay_compensation_s not finite");
  for (std::size_t k = 0; k < c.plan.size(); ++k) {
    const PlanStep& u = c.plan[k];
    if (!std::isfinite(u.thrust_mps2) || !std::isfinite(u.roll_rad) || !std::isfinite(u.pitch_rad) ||
        !std::isfinite(u.yaw_rate_rad_s))
      return reject(RejectReason::kNonFinite, who() + ": plan[" + std::to_string(k) + "] not finite");
  }
  // 2. range: status, dt, length, every step within the vehicle's input limits, stamp not from the future
  const InputLimits& L = limits_.inputs;
  if (c.status > static_cast<std::uint8_t>(CommandStatus::kSafePlan))
    return reject(RejectReason::kRange, who() + ": status " + std::to_string(c.status) + " unknown (0..2)");
  if (c.dt_s < limits_.dt_min_s || c.dt_s > limits_.dt_max_s)
    return reject(RejectReason::kRange, who() + ": dt_s=" + num(c.dt_s) + " outside [validation.dt_min_s, validation.dt_max_s]");
  if (c.plan.empty() || c.plan.size() > static_cast<std::size_t>(limits_.max_plan_steps))
    return reject(RejectReason::kRange, who() + ": plan length " + std::to_string(c.plan.size()) + " outside [1, " +
                                            std::to_string(limits_.max_plan_steps) + "]");
  for (std::size_t k = 0; k < c.plan.size(); ++k) {
    const PlanStep& u = c.plan[k];
    if (u.thrust_mps2 < L.thrust_min_mps2 || u.thrust_mps2 > L.thrust_max_mps2 || std::fabs(u.roll_rad) > L.max_tilt_rad ||
        std::fabs(u.pitch_rad) > L.max_tilt_rad || std::fabs(u.yaw_rate_rad_s) > L.max_yaw_rate_rad_s)
      return reject(RejectReason::kRange, who() + ": plan[" + std::to_string(k) + "] outside the vehicle.* input limits");
  }
  if (c.odom_stamp_ns > now_ns)
    return reject(RejectReason::kRange, who() + ": odom_stamp is in the future of the robot clock");
  // 3. stale on the robot clock (no synchronisation needed: both stamps are robot time)
  if (now_ns - c.odom_stamp_ns > limits_.max_age_ns)
    return reject(RejectReason::kStale, who() + ": age " + num(ns_to_s(now_ns - c.odom_stamp_ns)) +
                                            " s > validation.max_age_s");
  // 4. order: per-controller sequence, and odometry newer than any accepted (first replica wins)
  if (const auto it = last_seq_.find(c.controller_id); it != last_seq_.end() && c.seq <= it->second)
    return reject(RejectReason::kOrder, who() + ": seq not newer than " + std::to_string(it->second));
  if (last_odom_stamp_ns_ && c.odom_stamp_ns <= *last_odom_stamp_ns_)
    return reject(RejectReason::kOrder, who() + ": odom_stamp not newer than the last accepted command's");
  // 5. coverage of the current robot time
  const TimeNs dt_ns = static_cast<TimeNs>(std::llround(c.dt_s * 1e9));
  if (!covers(c.plan_start_ns, dt_ns, c.plan.size(), now_ns)) {
    const bool early = now_ns < c.plan_start_ns - limits_.early_tolerance_ns;
    Verdict v = reject(RejectReason::kCoverage,
                       who() + (early ? ": plan starts " + num(ns_to_s(c.plan_start_ns - now_ns)) +
                                          " s after now (more than validation.early_tolerance_s ahead)"
                                    : ": plan [start, start + n dt) ends before now"));
    v.early = early;
    return v;
  }
  return Verdict{};
}

void CommandValidator::accept(const MpcCommand& c) {
  last_seq_[c.controller_id] = c.seq;
  last_odom_stamp_ns_ = c.odom_stamp_ns;
}

void CommandValidator::reset() {
  last_seq_.clear();
  last_odom_stamp_ns_.reset();
}

}  // namespace edgefly::relay
