// The MPC's input gate: what reaches the controller, one implementation for edgefly-mpc and for
// every vehicle of edgefly-mpc-fleet (a check added here applies to a single vehicle and to a fleet
// alike; test/unit/mpc/test_input_gate.cpp, test/integration/rogue_odometry_test.cpp).
//   Odometry checks, in this order; the first that fails is the reason counted:
//     nonfinite  NaN/Inf or a non-unit quaternion (convert::from_msg's verdict)
//     range      |x|, |y| or |z| > odom_max_position_m, or |v_W| > odom_max_speed_mps: finite but
//                implausible (a plan solved from it is within the input limits: the relay could not
//                tell it from a good one)
//     future     stamped more than max_odom_future_s ahead of the edge clock (only with timing.clocks
//                synchronized), or, with any clocks, a stamp jump: its lag (edge receive - robot stamp)
//                is more than max_odom_jump_s below the smallest lag of the accepted samples (clock
//                offset plus the shortest delay: the offset cancels, whatever its size). Accepted, one
//                such sample would make every genuine sample after it "out of order". A robot clock
//                that really stepped forward is taken up once its new timeline has run consistently
//                for kReanchorS with no sample accepted (reanchors()).
//     order      stamp not newer than the last accepted (duplicates, reordering, replays)
//     stale      older than max_odom_age_s on the edge clock; only with timing.clocks synchronized
//   The rate limit: at most rate_hz solves, on the odometry stamps (solve_due: a token bucket).
//   The delay to compensate: delay_source, with the relay's measured RTTs through RttFilter.
// Clocks: an odometry stamp is on the robot's clock, its receive time on the edge's. Order and rate
// use the stamps alone; only cross_clock() compares the two clocks (future, stale), and only when the
// operator declares them synchronised (timing.clocks synchronized: one host, chrony or PTP). With
// independent clocks (the default: robot and edge are two machines) a robot clock offset of any size
// must not reject a sample, so those two checks are off, and the delay to compensate never falls
// back to "edge now minus robot stamp" (wrong by the offset): until the relay's first RTTs arrive
// it is 0 (issue 16: ages on one clock at a time; the relay judges ages on the robot clock).
// Not thread-safe: the caller serialises (edgefly-mpc holds its input mutex, the fleet its slot's).
#pragma once

#include "edgefly/common/loop_types.hpp"
#include "edgefly/common/types.hpp"
#include "edgefly/mpc/rtt_filter.hpp"

#include <cstdint>
#include <optional>
#include <string>

namespace edgefly::params {
class Table;
}

namespace edgefly::mpc {

/// The gate's keys (top level of the MPC's config, the same in edgefly-mpc and edgefly-mpc-fleet).
struct GateParams {
  double rate_hz = 100.0;              // max solves per second (per vehicle), on odometry stamps
  double max_odom_age_s = 0.5;         // edge receive - odometry stamp beyond this: stale (0 = off)
  double max_odom_future_s = 0.5;      // odometry stamp - edge receive beyond this: future (0 = off)
  double max_odom_jump_s = 0.5;        // smallest accepted lag - this sample's lag beyond this: future (0 = off)
  double odom_max_position_m = 1e4;    // |x|, |y|, |z| beyond this: implausible
  double odom_max_speed_mps = 100.0;   // |v_W| beyond this: implausible
  std::string delay_source = "feedback";  // feedback (the relay's measured RTT), odom_age, fixed
  double fixed_delay_s = 0.0;          // with delay_source fixed
  std::string clocks = "independent";  // timing.clocks: independent | synchronized (robot vs edge clock)
};

/// Declares the gate's keys (default = the field's value, range, help).
void bind(params::Table& table, GateParams& p);

/// Why an odometry sample was refused (the order of the checks).
enum class OdomReject : std::uint8_t { kNonFinite = 0, kRange, kFuture, kOrder, kStale };
constexpr int kOdomRejectReasons = 5;
/// "nonfinite", "range", "future", "order", "stale": the reason label of edgefly_mpc_odom_rejected_total.
const char* to_string(OdomReject r);

class InputGate {
 public:
  /// Solves the rate limit's bucket holds: 2 absorbs stamp jitter up to half a period either way.
  static constexpr int kRateBurst = 2;
  /// [s of edge time] How long a jumped timeline must run consistently, with no sample accepted,
  /// before the gate takes it as the robot clock's new one.
  static constexpr double kReanchorS = 1.0;

  /// Throws std::invalid_argument for a delay_source other than feedback, odom_age, fixed, a clocks
  /// other than independent, synchronized, and delay_source odom_age with independent clocks.
  explicit InputGate(const GateParams& params);

  /// Judges one odometry sample: `finite` is convert::from_msg's verdict on it, `s` the converted
  /// sample (s.stamp_ns on the robot clock), receive_edge_ns the edge clock at its receipt. An
  /// accepted sample becomes the newest (for the order check); a refused one is counted by reason.
  std::optional<OdomReject> check_odometry(bool finite, const OdometrySample& s, TimeNs receive_edge_ns);
  /// A log line for a refusal: the value, the limit, the key.
  std::string describe(OdomReject r, const OdometrySample& s, TimeNs receive_edge_ns) const;

  /// The rate limit, on the robot's sample clock (odometry stamps), never on arrival or solve
  /// times: a token bucket that gains one solve per 1/rate_hz of stamp time and holds at most
  /// kRateBurst. A stream at rate_hz whose stamps jitter by up to +-period/2 (around any phase) is
  /// solved sample for sample, a late or queued solve does not make the next punctual sample "too
  /// soon", and a faster stream is thinned to rate_hz (after a gap, at most kRateBurst solves come
  /// back to back). True: solve the sample stamped stamp_ns; false: skip it (counted in
  /// skipped_rate()). Call with the stamps in increasing order (the order check's guarantee).
  bool solve_due(TimeNs stamp_ns);

  /// A relay-measured RTT [ms] of this controller's commands (LoopTiming.rtt_ms); non-finite or
  /// negative values are ignored.
  void on_rtt_ms(double rtt_ms);
  /// [s] The delay to compensate per delay_source: fixed_delay_s, the RTT filter's estimate
  /// (feedback), or NaN (odom_age). Before RttFilter's minimum count, feedback gives NaN with
  /// synchronised clocks (NaN makes the controller use the odometry's age on the edge clock) and 0
  /// with independent clocks (that age would be off by the clock offset).
  double delay_s() const;
  /// True with timing.clocks synchronized: the cross-clock checks are on.
  bool clocks_synchronized() const { return synchronized_; }

  const OdomRejections& rejected() const { return rejected_; }
  std::uint64_t rejected(OdomReject r) const;
  std::uint64_t skipped_rate() const { return skipped_rate_; }
  /// How often a jumped robot timeline was taken up (kReanchorS).
  std::uint64_t reanchors() const { return reanchors_; }
  const RttFilter& rtt_filter() const { return rtt_; }
  const GateParams& params() const { return params_; }

 private:
  enum class Delay { kFeedback, kOdomAge, kFixed };
  struct ClockChecks {
    bool future = false;
    bool stale = false;
  };
  /// The checks that compare the robot's stamp with the edge's receive time: the only place the
  /// two clocks meet.
  ClockChecks cross_clock(TimeNs stamp_robot_ns, TimeNs receive_edge_ns) const;
  bool implausible(const OdometrySample& s) const;
  /// [ns] How far the sample is ahead of the robot timeline seen so far: the smallest lag (edge
  /// receive - robot stamp) of the accepted samples minus this one's. The clock offset cancels; a
  /// delayed sample (a drained backlog) has a larger lag and is never ahead, a fresh one after it is
  /// not ahead either (the comparison is with the smallest lag, not with the last sample's).
  TimeNs jump_ns(TimeNs stamp_robot_ns, TimeNs receive_edge_ns) const;
  /// A jumped sample extends the candidate timeline (or starts one); true once it has run kReanchorS.
  bool extends_candidate(TimeNs stamp_robot_ns, TimeNs receive_edge_ns);
  std::uint64_t& counter(OdomReject r);

  GateParams params_;
  Delay delay_;
  bool synchronized_ = false;
  TimeNs period_ns_;
  RttFilter rtt_;
  OdomRejections rejected_;
  std::uint64_t skipped_rate_ = 0;
  bool have_accepted_ = false;
  TimeNs last_accepted_stamp_ns_ = 0;
  TimeNs min_lag_ns_ = 0;              // the smallest edge receive - robot stamp of the accepted samples (have_accepted_)
  bool have_candidate_ = false;        // a jumped timeline since the last accepted sample
  TimeNs candidate_first_receive_ns_ = 0;
  TimeNs candidate_stamp_ns_ = 0;      // its newest sample
  TimeNs candidate_receive_ns_ = 0;
  std::uint64_t reanchors_ = 0;
  bool have_rate_stamp_ = false;
  TimeNs rate_stamp_ns_ = 0;  // stamp of the last sample the rate limit judged
  TimeNs credit_ns_ = 0;      // the bucket, in stamp time: one solve costs one period
};

}  // namespace edgefly::mpc
