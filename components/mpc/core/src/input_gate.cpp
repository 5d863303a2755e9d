// The MPC's input gate (see input_gate.hpp).
#include "edgefly/mpc/input_gate.hpp"

#include "edgefly/common/params.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace edgefly::mpc {

void bind(params::Table& t, GateParams& p) {
  t.add("rate_hz", &p.rate_hz,
        "maximum solve rate (per vehicle), on odometry stamps: a bucket of 1/rate_hz per solve holding two; a stream "
        "at rate_hz with stamp jitter up to half a period is solved whole, a faster one thinned to rate_hz (skipped "
        "samples: edgefly_mpc_rate_skipped_total). Solves are triggered by odometry arrival",
        1.0, 1000.0);
  t.add("max_odom_age_s", &p.max_odom_age_s,
        "odometry older than this on the edge clock is stale and rejected (0 = off; only with timing.clocks "
        "synchronized: it compares the robot's stamp with the edge clock)",
        0.0, 10.0);
  t.add("max_odom_future_s", &p.max_odom_future_s,
        "odometry stamped further ahead of the edge clock is rejected (0 = off; only with timing.clocks synchronized)",
        0.0, 10.0);
  t.add("max_odom_jump_s", &p.max_odom_jump_s,
        "odometry whose lag (edge receive minus robot stamp) is this much below the smallest lag of the accepted "
        "samples is rejected as future, with any timing.clocks (the clock offset cancels); a robot clock step is "
        "taken up after 1 s of a consistent new timeline (0 = off)",
        0.0, 10.0);
  t.add("odom_max_position_m", &p.odom_max_position_m, "odometry with |x|, |y| or |z| above this is rejected (range)",
        1.0, 1e9);
  t.add("odom_max_speed_mps", &p.odom_max_speed_mps, "odometry with |v_W| above this is rejected (range)", 0.1, 1e6);
  t.add("delay_source", &p.delay_source,
        "delay compensation horizon: feedback (the relay's measured RTT), odom_age (edge now minus the odometry "
        "stamp: needs timing.clocks synchronized), fixed",
        {"feedback", "odom_age", "fixed"});
  t.add("fixed_delay_s", &p.fixed_delay_s, "delay used with delay_source fixed", 0.0, 1.0);
  t.add("timing.clocks", &p.clocks,
        "robot and edge clocks: independent (two hosts, the default: every age is judged on one clock, "
        "max_odom_age_s / max_odom_future_s are off, no delay before the relay's first RTTs) or synchronized "
        "(one host, or chrony/PTP across hosts: the cross-clock checks are on)",
        {"independent", "synchronized"});
}

const char* to_string(OdomReject r) {
  switch (r) {
    case OdomReject::kNonFinite: return "nonfinite";
    case OdomReject::kRange: return "range";
    case OdomReject::kFuture: return "future";
    case OdomReject::kOrder: return "order";
    case OdomReject::kStale: return "stale";
  }
  return "?";
}

InputGate::InputGate(const GateParams& params)
    : params_(params), period_ns_(static_cast<TimeNs>(std::llround(1e9 / params.rate_hz))) {
  if (params.delay_source == "feedback") delay_ = Delay::kFeedback;
  else if (params.delay_source == "odom_age") delay_ = Delay::kOdomAge;
  else if (params.delay_source == "fixed") delay_ = Delay::kFixed;
  else
    throw std::invalid_argument("delay_source: '" + params.delay_source + "' is not feedback, odom_age or fixed");
  if (params.clocks == "synchronized") synchronized_ = true;
  else if (params.clocks != "independent")
    throw std::invalid_argument("timing.clocks: '" + params.clocks + "' is not independent or synchronized");
  if (delay_ == Delay::kOdomAge && !synchronized_)
    throw std::invalid_argument(
        "delay_source: odom_age compares the robot's stamp with the edge clock; set timing.clocks=synchronized "
        "(only if they are: one host, chrony or PTP) or use delay_source feedback");
  if (!(params.rate_hz > 0.0) || !std::isfinite(params.rate_hz))
    throw std::invalid_argument("rate_hz: " + std::to_string(params.rate_hz) + " must be a positive number");
}

InputGate::ClockChecks InputGate::cross_clock(TimeNs stamp_robot_ns, TimeNs receive_edge_ns) const {
  ClockChecks c;
  if (!synchronized_) return c;  // two unrelated clocks: their difference says nothing about age
  const double ahead_s = ns_to_s(stamp_robot_ns - receive_edge_ns);
  c.future = params_.max_odom_future_s > 0 && ahead_s > params_.max_odom_future_s;
  c.stale = params_.max_odom_age_s > 0 && -ahead_s > params_.max_odom_age_s;
  return c;
}

bool InputGate::implausible(const OdometrySample& s) const {
  return !odometry_plausible(s, params_.odom_max_position_m, params_.odom_max_speed_mps);
}

namespace {
// OdomRejections' field of each OdomReject, in enum order.
constexpr std::uint64_t OdomRejections::*kCounterOf[kOdomRejectReasons] = {
    &OdomRejections::nonfinite, &OdomRejections::range, &OdomRejections::future, &OdomRejections::order,
    &OdomRejections::stale};
}  // namespace

std::uint64_t& InputGate::counter(OdomReject r) { return rejected_.*kCounterOf[static_cast<std::size_t>(r)]; }

std::uint64_t InputGate::rejected(OdomReject r) const { return rejected_.*kCounterOf[static_cast<std::size_t>(r)]; }

std::optional<OdomReject> InputGate::check_odometry(bool finite, const OdometrySample& s, TimeNs receive_edge_ns) {
  std::optional<OdomReject> why;
  bool reanchored = false;
  if (!finite) {
    why = OdomReject::kNonFinite;
  } else if (implausible(s)) {
    why = OdomReject::kRange;
  } else {
    const ClockChecks clocks = cross_clock(s.stamp_ns, receive_edge_ns);
    const bool jumped = have_accepted_ && params_.max_odom_jump_s > 0 &&
                        ns_to_s(jump_ns(s.stamp_ns, receive_edge_ns)) > params_.max_odom_jump_s;
    if (clocks.future) why = OdomReject::kFuture;
    else if (jumped && !(reanchored = extends_candidate(s.stamp_ns, receive_edge_ns))) why = OdomReject::kFuture;
    else if (have_accepted_ && s.stamp_ns <= last_accepted_stamp_ns_) why = OdomReject::kOrder;
    else if (clocks.stale) why = OdomReject::kStale;
  }
  if (why) {
    ++counter(*why);
    return why;
  }
  // The smallest lag yet: clock offset + the shortest one-way delay. A robot clock running fast
  // lowers it sample by sample (drift), a reanchor (a clock step) sets it.
  const TimeNs lag = receive_edge_ns - s.stamp_ns;
  if (!have_accepted_ || lag < min_lag_ns_ || reanchored) min_lag_ns_ = lag;
  have_accepted_ = true;
  have_candidate_ = false;
  last_accepted_stamp_ns_ = s.stamp_ns;
  return std::nullopt;
}

TimeNs InputGate::jump_ns(TimeNs stamp_robot_ns, TimeNs receive_edge_ns) const {
  return min_lag_ns_ - (receive_edge_ns - stamp_robot_ns);
}

bool InputGate::extends_candidate(TimeNs stamp_robot_ns, TimeNs receive_edge_ns) {
  // Consistent with the candidate's newest sample: newer, and advanced with the edge clock within
  // max_odom_jump_s. A lone rogue sample starts a candidate that the next genuine (accepted) sample ends.
  const bool consistent =
      have_candidate_ && stamp_robot_ns > candidate_stamp_ns_ &&
      std::abs(ns_to_s((stamp_robot_ns - candidate_stamp_ns_) - (receive_edge_ns - candidate_receive_ns_))) <=
          params_.max_odom_jump_s;
  if (!consistent) {
    have_candidate_ = true;
    candidate_first_receive_ns_ = receive_edge_ns;
  }
  candidate_stamp_ns_ = stamp_robot_ns;
  candidate_receive_ns_ = receive_edge_ns;
  if (ns_to_s(receive_edge_ns - candidate_first_receive_ns_) < kReanchorS) return false;
  ++reanchors_;
  return true;
}

std::string InputGate::describe(OdomReject r, const OdometrySample& s, TimeNs receive_edge_ns) const {
  char text[256];
  switch (r) {
    case OdomReject::kNonFinite:
      return "non-finite field or non-unit quaternion";
    case OdomReject::kRange:
      std::snprintf(text, sizeof text,
                    "p_W (%.1f, %.1f, %.1f) m / |v_W| %.1f m/s outside odom_max_position_m %g / odom_max_speed_mps %g",
                    s.p_W.x(), s.p_W.y(), s.p_W.z(), s.v_W.norm(), params_.odom_max_position_m,
                    params_.odom_max_speed_mps);
      return text;
    case OdomReject::kFuture:
      if (cross_clock(s.stamp_ns, receive_edge_ns).future) {
        std::snprintf(text, sizeof text, "stamped %.3f s ahead of the edge clock (max_odom_future_s %.3f)",
                      ns_to_s(s.stamp_ns - receive_edge_ns), params_.max_odom_future_s);
      } else {
        std::snprintf(text, sizeof text,
                      "stamped %.3f s ahead of the robot timeline seen so far (the smallest edge receive minus "
                      "robot stamp of the accepted samples; max_odom_jump_s %.3f)",
                      ns_to_s(jump_ns(s.stamp_ns, receive_edge_ns)), params_.max_odom_jump_s);
      }
      return text;
    case OdomReject::kOrder:
      std::snprintf(text, sizeof text, "stamp %lld not newer than the last accepted %lld",
                    static_cast<long long>(s.stamp_ns), static_cast<long long>(last_accepted_stamp_ns_));
      return text;
    case OdomReject::kStale:
      std::snprintf(text, sizeof text, "%.3f s old (max_odom_age_s %.3f)", ns_to_s(receive_edge_ns - s.stamp_ns),
                    params_.max_odom_age_s);
      return text;
  }
  return "?";
}

bool InputGate::solve_due(TimeNs stamp_ns) {
  // Why a bucket (test_input_gate.cpp shows each case): edgefly-mpc skipped a sample stamped less
  // than 3/4 of a period after the last solved one, which judges pairs of jittered stamps and drops
  // about a quarter of a 100 Hz stream jittered by +-4.5 ms. edgefly-mpc-fleet skipped one earlier
  // than half a period before a due-time grid anchored at its first sample: close, but a late first
  // sample costs an early second one. The bucket judges the number of samples against the stamp
  // time they span, which jitter below half a period cannot change: none is dropped, whatever the
  // phase, and a faster stream is thinned to rate_hz as before.
  const TimeNs capacity = kRateBurst * period_ns_;
  if (!have_rate_stamp_) {
    credit_ns_ = capacity;
  } else if (stamp_ns > rate_stamp_ns_) {
    credit_ns_ = std::min(capacity, credit_ns_ + (stamp_ns - rate_stamp_ns_));
  }
  if (!have_rate_stamp_ || stamp_ns > rate_stamp_ns_) rate_stamp_ns_ = stamp_ns;
  have_rate_stamp_ = true;
  if (credit_ns_ < period_ns_) {
    ++skipped_rate_;
    return false;
  }
  credit_ns_ -= period_ns_;
  return true;
}

void InputGate::on_rtt_ms(double rtt_ms) { rtt_.add(rtt_ms * 1e-3); }

double InputGate::delay_s() const {
  switch (delay_) {
    case Delay::kFixed: return params_.fixed_delay_s;
    case Delay::kFeedback: {
      const double d = rtt_.estimate();
      return std::isfinite(d) || synchronized_ ? d : 0.0;
    }
    case Delay::kOdomAge: break;
  }
  return NAN;
}

}  // namespace edgefly::mpc
