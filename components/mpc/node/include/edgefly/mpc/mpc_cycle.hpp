// One vehicle's MPC at the message boundary: the per-cycle path of edgefly-mpc and of every
// vehicle of edgefly-mpc-fleet, written once. Odometry, reference and loop-timing messages come in
// (converted by convert.hpp, judged by the input gate), the controller steps, and the command and
// diagnostics messages go out, with the same metrics in both executables. It owns no DDS entity:
// the executables own readers, writers, threads and locks, and tests call it directly
// (test/unit/mpc/test_mpc_cycle.cpp runs it in a loop and counts allocations: none).
//
// Threads. The input side (on_odometry, commit_reference, on_loop_timing, ready, take, health) is
// called under the caller's lock; convert_reference() by the reference listener alone, without the
// lock (its scratch is the listener's); solve() by one solving thread at a time, without the lock,
// after take() returned true.
#pragma once

#include "edgefly/common/loop_types.hpp"
#include "edgefly/common/metrics.hpp"
#include "edgefly/mpc/command_output.hpp"
#include "edgefly/mpc/controller.hpp"
#include "edgefly/mpc/input_gate.hpp"

#include <edgefly/msg/LoopTiming.h>
#include <edgefly/msg/MpcCommand.h>
#include <edgefly/msg/MpcDiagnostics.h>
#include <edgefly/msg/RelayStatus.h>
#include <nav_msgs/msg/Odometry.h>
#include <trajectory_msgs/msg/MultiDOFJointTrajectory.h>

#include <array>
#include <atomic>
#include <cstdint>
#include <optional>
#include <string>

namespace edgefly::mpc {

struct CycleOptions {
  std::string controller_id = "mpc-a";  // carried in every command; loop timing of other ids is ignored
  std::uint64_t edge_host_id = 0;       // host_id() of this machine
  int diagnostics_every = 10;           // 0: none; K: every K-th solve, and at once after a solve that
                                        // is not OK or after which an input was rejected
};

/// What the last solve() produced.
struct SolveOutcome {
  const Result* result = nullptr;
  SolveStamps stamps;
  TimeNs send_ns = 0;        // edge clock, stamped into the command just before solve() returned
  bool diagnostics = false;  // diagnostics_msg() holds this solve's diagnostics: publish it
};

class MpcCycle {
 public:
  /// labels: extra metric labels of this vehicle ("" or vehicle="uav3"). Throws params::ConfigError
  /// / std::invalid_argument on invalid parameters (Controller, InputGate).
  MpcCycle(const Params& mpc, const GateParams& gate, const CycleOptions& options, metrics::Registry& registry,
           const std::string& labels);
  MpcCycle(const MpcCycle&) = delete;
  MpcCycle& operator=(const MpcCycle&) = delete;

  // ---- input side (under the caller's lock) ----
  /// Converts and judges one odometry message received at receive_edge_ns (edge wall clock). An
  /// accepted sample becomes the newest input; a refused one is counted by reason (metrics too).
  std::optional<OdomReject> on_odometry(const nav_msgs::msg::Odometry& m, TimeNs receive_edge_ns);
  /// A log line for the last refusal of on_odometry.
  std::string describe_rejection() const;
  /// Once after the gate took up a jumped robot timeline (InputGate::reanchors): a log line; else "".
  std::string take_reanchor_notice();
  /// Converts a reference message into the listener's scratch (reference listener only, no lock).
  bool convert_reference(const trajectory_msgs::msg::MultiDOFJointTrajectory& m);
  /// Under the lock, after convert_reference: its result becomes the current reference (ok) or is
  /// counted as rejected (!ok).
  void commit_reference(bool ok);
  /// The relay's timing of one command: its RTT feeds the delay estimate (other controllers' are ignored).
  void on_loop_timing(const edgefly::msg::LoopTiming& m);
  /// The relay's status: what the vehicle flew (RelayStatus.applied*) becomes the controller's
  /// feedback at the next take(). False (counted) if it does not convert (unknown state, non-finite input).
  bool on_relay_status(const edgefly::msg::RelayStatus& m);
  /// Relay status messages taken as feedback (newer than the one held), and refused (under the lock).
  std::uint64_t feedback_taken() const { return feedback_taken_; }
  std::uint64_t feedback_refused() const { return feedback_refused_; }
  /// A new odometry sample and a reference are there.
  bool ready() const { return odom_new_ && have_ref_; }
  /// Robot-clock stamp of the newest accepted odometry sample (the fleet's deadline order).
  TimeNs newest_stamp_ns() const { return odom_.stamp_ns; }
  /// Takes the newest inputs for solve() if ready() and due under the rate limit (a sample the rate
  /// limit skips is consumed and counted). False: nothing to solve.
  bool take();

  // ---- solve side (one thread, no lock) ----
  /// One controller step from what take() took; fills command_msg() (send stamp taken last) and,
  /// when due, diagnostics_msg().
  const SolveOutcome& solve();
  const edgefly::msg::MpcCommand& command_msg() const { return cmd_msg_; }
  const edgefly::msg::MpcDiagnostics& diagnostics_msg() const { return diag_msg_; }
  std::uint64_t solves() const { return solves_.load(std::memory_order_relaxed); }  // any thread
  std::uint64_t safe_plans() const { return safe_plans_.load(std::memory_order_relaxed); }

  // ---- health (under the lock) ----
  enum class Health { kWaiting, kSolving, kStuck };
  /// kWaiting: no reference or no odometry within timeout_s; kStuck: inputs arrive but no solve
  /// for longer than timeout_s; else kSolving.
  Health health(TimeNs now_mono_ns, double timeout_s) const;

  const InputGate& gate() const { return gate_; }
  std::uint64_t ref_rejected() const { return ref_rejected_; }
  const Controller& controller() const { return controller_; }

 private:
  Controller controller_;
  InputGate gate_;
  std::uint64_t reanchors_seen_ = 0;
  CycleOptions options_;

  // input side (caller's lock)
  OdometrySample odom_;              // newest accepted
  TimeNs odom_receive_ns_ = 0;       // edge wall clock at its receipt
  bool odom_new_ = false;
  OdometrySample rejected_sample_;   // the last refused one (describe_rejection)
  TimeNs rejected_receive_ns_ = 0;
  OdomReject rejected_reason_ = OdomReject::kNonFinite;
  ReferencePreview ref_, ref_in_;    // ref_in_: the listener's scratch
  bool ref_in_ok_ = false;
  bool have_ref_ = false;
  std::uint64_t ref_rejected_ = 0;
  LoopTimingSample timing_in_;       // scratch of on_loop_timing
  RelayStatusSample status_in_;      // scratch of on_relay_status
  AppliedFeedback feedback_;         // the newest relay feedback
  bool have_feedback_ = false;
  std::uint64_t feedback_taken_ = 0, feedback_refused_ = 0;
  TimeNs last_input_mono_ns_ = 0;

  // taken by take() for solve()
  OdometrySample work_odom_;
  TimeNs work_receive_ns_ = 0;
  ReferencePreview work_ref_;        // copy-assigned: its storage is reused
  double work_delay_s_ = 0.0;
  OdomRejections work_rejected_;
  std::uint64_t work_ref_rejected_ = 0;
  AppliedFeedback work_feedback_;
  bool work_have_feedback_ = false;

  // solve side
  std::uint64_t seq_;
  std::atomic<std::uint64_t> solves_{0}, safe_plans_{0};  // read by the node's summary at shutdown
  std::atomic<TimeNs> last_solve_mono_ns_{0};  // read by health() from the HTTP thread
  OdomRejections diag_rejected_;               // the counters the last diagnostics carried
  std::uint64_t diag_ref_rejected_ = 0;
  MpcCommand cmd_;
  MpcDiagnosticsSample diag_;
  edgefly::msg::MpcCommand cmd_msg_;
  edgefly::msg::MpcDiagnostics diag_msg_;
  SolveOutcome outcome_;

  metrics::Counter& m_solves_;
  std::array<metrics::Counter*, kOdomRejectReasons> m_odom_rejected_{};
  metrics::Counter& m_ref_rejected_;
  metrics::Counter& m_rate_skipped_;
  metrics::Counter& m_safe_plans_;
  metrics::Histogram& m_solve_us_;
  metrics::Histogram& m_exec_ms_;
  metrics::Gauge& m_delay_s_;
  metrics::Counter& m_feedback_;
  metrics::Counter& m_feedback_rejected_;
  metrics::Counter& m_steps_without_feedback_;
};

}  // namespace edgefly::mpc
