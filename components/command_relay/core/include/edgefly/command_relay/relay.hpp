// The robot-side relay between the edge MPC and the vehicle: validates commands, plays the buffered
// plan at the robot's current time (absorbing delay, jitter and short losses; or from its arrival,
// Params::playback) and runs the failsafe
//   WAIT -> NOMINAL -> COAST -> FALLBACK -> LAND -> DISARMED   (docs/relay.md).
// Single-threaded: the node calls on_*() and tick() from one executor; nothing here blocks.
#pragma once

#include "edgefly/command_relay/command_validator.hpp"
#include "edgefly/command_relay/fallback_controller.hpp"
#include "edgefly/command_relay/input_limiter.hpp"
#include "edgefly/command_relay/loop_timing.hpp"
#include "edgefly/command_relay/relay_params.hpp"
#include "edgefly/common/loop_types.hpp"

#include <array>
#include <cstdint>
#include <optional>
#include <string>

namespace edgefly::relay {

/// RelayStatus.state, numbered and named by the IDL constants (edgefly/common/types.hpp).
using edgefly::RelayState;
using edgefly::to_string;

struct RelayCounters {
  std::uint64_t accepted = 0;            // passed validation (SAFE_PLAN included)
  std::uint64_t safe_plan = 0;           // of those, SAFE_PLAN status: not fresh, plan not played
  std::array<std::uint64_t, kRejectReasons> rejected{};  // by RejectReason
  std::uint64_t odom_rejected = 0;       // non-finite, stale or out-of-order odometry
  std::uint64_t rejected_by(RejectReason r) const { return rejected[static_cast<std::size_t>(r)]; }
};

struct CommandResult {
  Verdict verdict;
  bool fresh = false;         // accepted and counts as fresh (status OK or MAX_ITERATIONS)
  bool timed = false;         // `timing` holds this command's timing: every accepted command, and early
                              // plans (Verdict::early)
  LoopTimingSample timing;    // meaningful when timed
};

class Relay {
 public:
  /// own_host_id: local_host_id() of this machine. Throws std::invalid_argument listing validate(params).
  Relay(const Params& params, std::uint64_t own_host_id);

  /// An MPC command received at now_ns (robot clock). The result is the relay's own, reused by the
  /// next call (no allocation per command): copy what must outlive it.
  const CommandResult& on_command(const MpcCommand& cmd, TimeNs now_ns);
  /// Vehicle odometry (for FALLBACK/LAND and landing detection); false if refused (and counted).
  bool on_odometry(const OdometrySample& odom, TimeNs now_ns);
  /// The reference point the vehicle should be at now (from the reference preview): the hold target.
  void on_reference_point(const Eigen::Vector3d& p_W, double yaw_rad);
  /// One control step at now_ns: state transitions, then the clamped and rate-limited output.
  AttitudeThrustCommand tick(TimeNs now_ns);
  /// Back to WAIT (e.g. re-arming after DISARMED), counters kept.
  void reset();

  RelayState state() const { return state_; }
  const RelayCounters& counters() const { return counters_; }
  const std::string& active_controller_id() const { return active_controller_; }
  std::uint64_t state_changes() const { return state_changes_; }
  std::uint64_t controller_switches() const { return controller_switches_; }
  /// [ms] RTT of the newest accepted command (NaN before the first).
  double last_command_rtt_ms() const { return last_rtt_ms_; }
  /// The relay's state and counters at now_ns as RelayStatus carries them, into `out` (reused: no
  /// allocation once the controller id has the capacity). The one place the status is assembled.
  void status(TimeNs now_ns, RelayStatusSample& out) const;
  /// The last output before conversion to newtons (mass-normalised thrust).
  const PlanStep& last_input() const { return limiter_.last(); }
  /// Position/yaw held by FALLBACK (and the xy of LAND); meaningful once FALLBACK was entered.
  const Eigen::Vector3d& hold_target_W() const { return hold_p_W_; }
  const Params& params() const { return params_; }

 private:
  bool fresh(TimeNs now_ns) const;
  bool plan_covers(TimeNs now_ns) const;
  bool odom_usable(TimeNs now_ns) const;
  void transition(RelayState next, TimeNs now_ns);
  void latch_hold_target(TimeNs now_ns);
  PlanStep playback(TimeNs now_ns) const;

  Params params_;
  bool play_on_arrival_;  // Params::playback == "on_arrival"
  TimeNs fresh_timeout_ns_, coast_max_ns_, fallback_timeout_ns_, odom_max_age_ns_;
  CommandValidator validator_;
  LoopTimingEstimator timing_;
  InputLimiter limiter_;
  FallbackGains gains_;

  RelayState state_ = RelayState::kWait;
  TimeNs state_since_ns_ = 0;
  std::optional<TimeNs> last_tick_ns_;
  std::uint64_t state_changes_ = 0;
  std::uint64_t controller_switches_ = 0;
  RelayCounters counters_;
  CommandResult result_;  // on_command's, reused
  double last_rtt_ms_;

  // buffered plan (the newest fresh command's)
  bool has_plan_ = false;
  TimeNs plan_start_ns_ = 0, plan_dt_ns_ = 1;  // robot time of step 0 as played (arrival with on_arrival)
  std::vector<PlanStep> plan_;
  std::string active_controller_;
  std::uint64_t plan_seq_ = 0;   // MpcCommand.seq of the buffered plan (0 before the first)
  bool played_plan_ = false;     // the last tick output a step of the buffered plan (NOMINAL, COAST)
  std::optional<TimeNs> last_fresh_ns_;
  int fresh_streak_ = 0;

  // fallback inputs
  std::optional<OdometrySample> odom_;
  std::optional<std::pair<Eigen::Vector3d, double>> reference_;
  Eigen::Vector3d hold_p_W_ = Eigen::Vector3d::Zero();
  double hold_yaw_rad_ = 0.0;
  bool hold_valid_ = false;
  double land_z0_m_ = 0.0;
};

}  // namespace edgefly::relay
