// The MPC controller that the node calls once per odometry sample (no DDS in here):
// odometry + reference preview -> delay-compensated initial state, references over the horizon,
// warm-started solve, and a plan of N steps with a yaw-rate command, or a hover safe plan.
#pragma once

#include <edgefly/common/types.hpp>
#include <edgefly/mpc/params.hpp>
#include <edgefly/mpc/problem.hpp>
#include <edgefly/mpc/solver.hpp>

#include <atomic>
#include <cstdint>
#include <memory>
#include <vector>

namespace edgefly::mpc {

/// MpcCommand.status (types.hpp). The safe plan is hover: T = g/thrust_scale, level, no yaw rate.
using Status = CommandStatus;

struct Result {
  std::vector<PlanStep> plan;        // N steps, preallocated; step k applies over [start + k dt, start + (k+1) dt)
  TimeNs plan_start_ns = 0;          // robot time of plan[0]: odom.stamp_ns + delay_compensation_s
  double dt_s = 0.01;                // [s] step of the plan
  Status status = Status::kSafePlan;
  int iterations = 0;                // solver iterations
  double cost = 0.0;                 // Eq. 2 cost of the plan; NaN when unknown (safe plan)
  double max_defect = 0.0;           // max dynamics defect of the solved trajectory
  double solve_time_us = 0.0;        // [us] wall time of the optimiser alone
  double delay_compensation_s = 0.0; // [s] how far the measured state was predicted ahead
  int reference_steps_held = 0;      // horizon points past the end of the preview (last sample held)
  const char* safe_plan_reason = ""; // why status is kSafePlan (static text), "" otherwise
  SolveStats solve_stats;            // the optimiser's own account of the solve (where the time went)
};

/// What the relay reports the vehicle flew (RelayStatus.applied*, robot clock), as the controller
/// uses it to predict over the delay (docs/relay.md, "Applied-input feedback").
struct AppliedFeedback {
  enum class Kind {
    kOwnPlan,     // playing this controller's plan `seq` (NOMINAL, COAST)
    kOtherPlan,   // playing another replica's plan (hot standby): its steps are unknown here
    kRelayInput,  // the relay's own input (FALLBACK, LAND): `input`, held over the whole prediction
    kIdle,        // WAIT, DISARMED: motors idle; nothing to predict with
  };
  TimeNs stamp_ns = 0;       // robot clock of the relay's tick
  Kind kind = Kind::kIdle;
  std::uint64_t seq = 0;     // kOwnPlan: the plan played
  PlanStep input;            // what the relay sent to the vehicle at stamp_ns
};

class Controller {
 public:
  /// Throws params::ConfigError (every problem, naming the key) when params are invalid.
  explicit Controller(const Params& params);
  ~Controller();
  Controller(const Controller&) = delete;
  Controller& operator=(const Controller&) = delete;

  /// One control step. delay_s [s]: expected odometry-sample-to-vehicle delay of this plan (the
  /// measured loop delay); NaN means "use now_ns - odom.stamp_ns" (one clock). Clamped to
  /// [0, delay.max_s]. The returned reference stays valid until the next call.
  /// plan_seq: the sequence number the plan will be sent with (matched against the relay's feedback).
  const Result& step(const OdometrySample& odom, const ReferencePreview& ref, TimeNs now_ns, double delay_s,
                     std::uint64_t plan_seq = 0);

  /// The relay's report of what the vehicle flew (newest stamp wins). With delay.applied_feedback,
  /// predict() and u_{-1} then use it: plans the relay did not play (rejected, or sent while it flew
  /// its own FALLBACK/LAND input) are not assumed flown, and its own input is held until a plan that
  /// started after the report. Feedback older than delay.feedback_max_age_s is not used.
  void on_applied(const AppliedFeedback& feedback);
  /// Steps that had fresh relay feedback to predict with, and those that had none (or it was off).
  /// Safe to read from another thread while step() runs.
  std::uint64_t steps_with_feedback() const { return steps_with_feedback_.load(std::memory_order_relaxed); }
  std::uint64_t steps_without_feedback() const { return steps_without_feedback_.load(std::memory_order_relaxed); }

  /// Forgets the warm start and the history of sent plans.
  void reset();

  /// Records that input u (yaw rate 0) has been applied from start_ns on, e.g. the command a vehicle
  /// flies at start-up; it becomes u_{-1} and the delay-compensation input until a plan is sent.
  void seed_sent_input(const InputVec& u, TimeNs start_ns);

  /// Forward prediction used by delay compensation: integrates the model from x (state at from_ns,
  /// yaw yaw_rad) to to_ns with the inputs the vehicle flies: the plans already returned, as far as
  /// the relay's feedback confirms them (hover before the first; safe plans are never played).
  /// Returns the state; *yaw_rad is advanced with the commanded yaw rates.
  StateVec predict(const StateVec& x, double* yaw_rad, TimeNs from_ns, TimeNs to_ns) const;

  const Params& params() const { return params_; }
  const ProblemData& problem() const { return data_; }  // the last problem solved
  Solver& solver() { return *solver_; }

 private:
  struct SentPlan {
    TimeNs start_ns = 0;
    std::uint64_t seq = 0;        // as sent (0: unknown, e.g. seeded)
    bool safe = false;            // a hover safe plan: the relay keeps its buffered plan instead
    std::vector<PlanStep> steps;  // N, preallocated
  };
  /// The feedback a prediction from t_ns uses: null when there is none fresh enough, the relay is
  /// idle, or delay.applied_feedback is off.
  const AppliedFeedback* feedback_at(TimeNs t_ns) const;
  /// Whether the relay plays (or will play) plan p, by feedback fb (null: every plan but safe ones).
  bool flown(const SentPlan& p, const AppliedFeedback* fb) const;
  /// The input the vehicle flies at t_ns (the latest flown plan started at or before t_ns, else the
  /// relay's reported input), or null if none is known; *step_end_ns: until when it holds.
  const PlanStep* sent_input_at(TimeNs t_ns, TimeNs* step_end_ns, const AppliedFeedback* fb) const;
  void fill_references(const ReferencePreview& ref, TimeNs plan_start_ns, double yaw_rad, double* yaw_rate_cmd);
  void safe_plan(const char* reason);
  void remember_plan(std::uint64_t seq);

  Params params_;
  ProblemData data_;
  std::unique_ptr<Solver> solver_;
  Result result_;
  std::vector<SentPlan> sent_;  // ring of the last plans, enough to cover delay.max_s
  int sent_head_ = 0;           // index of the newest
  int sent_count_ = 0;
  bool have_previous_ = false;
  TimeNs previous_start_ns_ = 0;
  bool have_feedback_ = false;
  AppliedFeedback feedback_;
  std::atomic<std::uint64_t> steps_with_feedback_{0};
  std::atomic<std::uint64_t> steps_without_feedback_{0};
};

}  // namespace edgefly::mpc
