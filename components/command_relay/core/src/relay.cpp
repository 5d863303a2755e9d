// The relay's state machine and plan playback. Transitions happen only in tick(), so the outcome of
// a timeline depends on the arrival times alone, not on the interleaving of callbacks.
#include "edgefly/command_relay/relay.hpp"

#include "edgefly/common/params.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace edgefly::relay {
namespace {

TimeNs to_ns(double t_s) { return static_cast<TimeNs>(std::llround(t_s * 1e9)); }

InputLimits input_limits(const Params& p) {
  const auto& v = p.vehicle;
  return {v.thrust_min_mps2, v.thrust_max_mps2, v.max_tilt_rad, v.max_yaw_rate_rad_s, v.thrust_rate_mps3, v.tilt_rate_rad_s};
}

ValidationLimits validation_limits(const Params& p) {
  ValidationLimits l;
  l.max_age_ns = to_ns(p.validation.max_age_s);
  l.dt_min_s = p.validation.dt_min_s;
  l.dt_max_s = p.validation.dt_max_s;
  l.max_plan_steps = p.validation.max_plan_steps;
  l.early_tolerance_ns = to_ns(p.validation.early_tolerance_s);
  l.inputs = input_limits(p);
  return l;
}

const Params& checked(const Params& p) {
  const auto errors = validate(p);
  if (!errors.empty()) throw std::invalid_argument(params::join(errors));
  return p;
}

bool finite(const Eigen::Vector3d& v) { return v.allFinite(); }

}  // namespace

Relay::Relay(const Params& params, std::uint64_t own_host_id)
    : params_(checked(params)),
      play_on_arrival_(params.playback == "on_arrival"),
      fresh_timeout_ns_(to_ns(params.failsafe.fresh_timeout_s)),
      coast_max_ns_(to_ns(params.failsafe.coast_max_s)),
      fallback_timeout_ns_(to_ns(params.failsafe.fallback_timeout_s)),
      odom_max_age_ns_(to_ns(params.odometry.max_age_s)),
      validator_(validation_limits(params)),
      timing_(own_host_id, params.timing.offset_window, params.timing.clocks == "synchronized"),
      limiter_(input_limits(params)),
      gains_{params.fallback.kp_xy, params.fallback.kd_xy, params.fallback.kp_z, params.fallback.kd_z,
             params.fallback.kp_yaw, params.fallback.max_accel_xy_mps2},
      last_rtt_ms_(std::numeric_limits<double>::quiet_NaN()) {
  plan_.reserve(static_cast<std::size_t>(params.validation.max_plan_steps));
}

const CommandResult& Relay::on_command(const MpcCommand& cmd, TimeNs now_ns) {
  CommandResult& r = result_;
  r.verdict = validator_.check(cmd, now_ns);
  r.fresh = false;
  r.timed = false;
  if (!r.verdict.accepted()) {
    ++counters_.rejected[static_cast<std::size_t>(*r.verdict.reason)];
    // A plan that starts too far ahead is not played, but its round trip is still reported: the MPC
    // sizes its delay compensation from this feedback, and feedback from accepted commands only would
    // lock it out for good once a burst of late arrivals has inflated its estimate.
    if (r.verdict.early) {
      timing_.on_command(cmd, now_ns, r.timing);
      r.timed = true;
    }
    return r;
  }
  validator_.accept(cmd);
  ++counters_.accepted;
  timing_.on_command(cmd, now_ns, r.timing);
  r.timed = true;
  last_rtt_ms_ = r.timing.rtt_ms;
  if (cmd.status == static_cast<std::uint8_t>(CommandStatus::kSafePlan)) {
    // The edge solver failed: its hover plan was solved from a state it could not track. Keep the
    // buffered plan, do not refresh, and break the recovery streak; the relay's own hold takes over.
    ++counters_.safe_plan;
    fresh_streak_ = 0;
    return r;
  }
  r.fresh = true;
  fresh_streak_ = (last_fresh_ns_ && now_ns - *last_fresh_ns_ <= fresh_timeout_ns_) ? fresh_streak_ + 1 : 1;
  last_fresh_ns_ = now_ns;
  has_plan_ = true;
  // timed: the plan's own timeline (steps that passed in transit are skipped); on_arrival: from now.
  plan_start_ns_ = play_on_arrival_ ? now_ns : cmd.plan_start_ns;
  plan_dt_ns_ = to_ns(cmd.dt_s);
  plan_.assign(cmd.plan.begin(), cmd.plan.end());  // capacity reserved: no allocation
  plan_seq_ = cmd.seq;
  if (cmd.controller_id != active_controller_) {
    if (!active_controller_.empty()) ++controller_switches_;
    active_controller_ = cmd.controller_id;
  }
  return r;
}

bool Relay::on_odometry(const OdometrySample& odom, TimeNs now_ns) {
  const bool ok = finite(odom.p_W) && finite(odom.v_W) && finite(odom.w_B) && odom.q_W_B.coeffs().allFinite() &&
                  std::fabs(odom.q_W_B.norm() - 1.0) < 0.1 && now_ns - odom.stamp_ns <= odom_max_age_ns_ &&
                  odom.stamp_ns <= now_ns && (!odom_ || odom.stamp_ns > odom_->stamp_ns);
  if (!ok) {
    ++counters_.odom_rejected;
    return false;
  }
  odom_ = odom;
  return true;
}

void Relay::on_reference_point(const Eigen::Vector3d& p_W, double yaw_rad) {
  if (finite(p_W) && std::isfinite(yaw_rad)) reference_ = std::make_pair(p_W, yaw_rad);
}

bool Relay::fresh(TimeNs now_ns) const { return last_fresh_ns_ && now_ns - *last_fresh_ns_ <= fresh_timeout_ns_; }

bool Relay::plan_covers(TimeNs now_ns) const {
  return has_plan_ && validator_.covers(plan_start_ns_, plan_dt_ns_, plan_.size(), now_ns);
}

bool Relay::odom_usable(TimeNs now_ns) const { return odom_ && now_ns - odom_->stamp_ns <= odom_max_age_ns_; }

void Relay::transition(RelayState next, TimeNs now_ns) {
  if (next == state_) return;
  if (next == RelayState::kFallback) latch_hold_target(now_ns);
  if (next == RelayState::kLand) land_z0_m_ = odom_usable(now_ns) ? odom_->p_W.z() : hold_p_W_.z();
  state_ = next;
  state_since_ns_ = now_ns;
  ++state_changes_;
}

void Relay::latch_hold_target(TimeNs now_ns) {
  const bool have_odom = odom_usable(now_ns);
  if (reference_ && (!have_odom || (reference_->first - odom_->p_W).norm() <= params_.fallback.max_hold_offset_m)) {
    hold_p_W_ = reference_->first;
    hold_yaw_rad_ = reference_->second;
    hold_valid_ = true;
  } else if (have_odom) {
    hold_p_W_ = odom_->p_W;  // the reference is far off (or unknown): hold where the vehicle is
    hold_yaw_rad_ = euler_zyx_rad(odom_->q_W_B).z();
    hold_valid_ = true;
  } else {
    hold_valid_ = false;
  }
}

PlanStep Relay::playback(TimeNs now_ns) const {
  // Step floor((now - start) / dt); before start (early tolerance) hold step 0.
  const TimeNs since = now_ns - plan_start_ns_;
  const std::size_t k = since <= 0 ? 0 : static_cast<std::size_t>(since / plan_dt_ns_);
  return plan_[std::min(k, plan_.size() - 1)];
}

AttitudeThrustCommand Relay::tick(TimeNs now_ns) {
  // 1. transitions
  const bool covers = plan_covers(now_ns);
  const bool recovered = fresh(now_ns) && covers && fresh_streak_ >= params_.failsafe.recover_count;
  switch (state_) {
    case RelayState::kWait:
      if (fresh(now_ns) && covers) transition(RelayState::kNominal, now_ns);
      break;
    case RelayState::kNominal:
      if (!covers) transition(RelayState::kFallback, now_ns);
      else if (!fresh(now_ns)) transition(RelayState::kCoast, now_ns);
      break;
    case RelayState::kCoast:
      if (recovered) transition(RelayState::kNominal, now_ns);
      else if (!covers || now_ns - state_since_ns_ > coast_max_ns_) transition(RelayState::kFallback, now_ns);
      break;
    case RelayState::kFallback:
      if (recovered) transition(RelayState::kNominal, now_ns);
      else if (now_ns - state_since_ns_ > fallback_timeout_ns_) transition(RelayState::kLand, now_ns);
      break;
    case RelayState::kLand:
      if (params_.failsafe.land_recovery && recovered) {
        transition(RelayState::kNominal, now_ns);
      } else if (odom_usable(now_ns) && odom_->p_W.z() < params_.land.landed_height_m &&
                 odom_->v_W.norm() < params_.land.landed_speed_mps) {
        transition(RelayState::kDisarmed, now_ns);
      }
      break;
    case RelayState::kDisarmed:
      break;
  }

  // 2. the input this state asks for
  AttitudeThrustCommand out;
  out.stamp_ns = now_ns;
  const double dt_s = last_tick_ns_ ? ns_to_s(now_ns - *last_tick_ns_) : 0.0;
  last_tick_ns_ = now_ns;
  PlanStep target;
  played_plan_ = false;
  switch (state_) {
    case RelayState::kWait:
    case RelayState::kDisarmed:
      limiter_.reset();  // motors idle: zero output, the next arming ramps up
      return out;
    case RelayState::kNominal:
    case RelayState::kCoast:
      target = playback(now_ns);
      played_plan_ = true;
      break;
    case RelayState::kFallback:
    case RelayState::kLand: {
      Eigen::Vector3d p_ref = hold_p_W_, v_ref = Eigen::Vector3d::Zero();
      if (state_ == RelayState::kLand) {
        p_ref.z() = land_z0_m_ - params_.land.rate_mps * ns_to_s(now_ns - state_since_ns_);
        v_ref.z() = -params_.land.rate_mps;
      }
      if (odom_usable(now_ns)) {
        if (!hold_valid_) {  // odometry came back after FALLBACK started blind
          latch_hold_target(now_ns);
          if (state_ == RelayState::kLand) land_z0_m_ = odom_->p_W.z(), state_since_ns_ = now_ns;
        }
        target = position_hold(gains_, limiter_.limits(), p_ref, v_ref, hold_yaw_rad_, *odom_);
      } else {
        // No usable odometry: level attitude at hover thrust (FALLBACK) or slightly below (LAND).
        target.thrust_mps2 = kGravity_mps2 * (state_ == RelayState::kLand ? params_.land.open_loop_thrust_ratio : 1.0);
      }
      break;
    }
  }
  // 3. clamp and rate limit, whatever produced the target
  const PlanStep u = limiter_.apply(target, dt_s);
  out.roll_rad = u.roll_rad;
  out.pitch_rad = u.pitch_rad;
  out.yaw_rate_rad_s = u.yaw_rate_rad_s;
  out.thrust_n = u.thrust_mps2 * params_.vehicle.mass_kg;
  return out;
}

void Relay::status(TimeNs now_ns, RelayStatusSample& out) const {
  out.stamp_ns = now_ns;
  out.state = state_;
  out.active_controller = active_controller_;  // capacity kept
  out.state_changes = state_changes_;
  out.controller_switches = controller_switches_;
  out.accepted = counters_.accepted;
  out.rejected_stale = counters_.rejected_by(RejectReason::kStale);
  out.rejected_order = counters_.rejected_by(RejectReason::kOrder);
  out.rejected_nonfinite = counters_.rejected_by(RejectReason::kNonFinite);
  out.rejected_range = counters_.rejected_by(RejectReason::kRange);
  out.rejected_coverage = counters_.rejected_by(RejectReason::kCoverage);
  out.odom_rejected = counters_.odom_rejected;
  out.last_command_rtt_ms = last_rtt_ms_;
  // What the vehicle flew at the last tick, for the edge's delay prediction (motors idle: all 0).
  const bool idle = state_ == RelayState::kWait || state_ == RelayState::kDisarmed;
  out.applied = idle ? PlanStep{0.0, 0.0, 0.0, 0.0} : limiter_.last();
  out.applied_from_plan = played_plan_ && !idle;
  out.applied_seq = plan_seq_;
}

void Relay::reset() {
  if (state_ != RelayState::kWait) ++state_changes_;
  state_ = RelayState::kWait;
  validator_.reset();
  limiter_.reset();
  has_plan_ = false;
  plan_.clear();
  plan_seq_ = 0;
  played_plan_ = false;
  last_fresh_ns_.reset();
  fresh_streak_ = 0;
  hold_valid_ = false;
  last_tick_ns_.reset();
}

}  // namespace edgefly::relay
