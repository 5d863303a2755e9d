// The MPC controller that the node calls once per odometry sample (no DDS in here):
// odometry + reference preview -> delay-compensated initial state, references over the horizon,
// warm-started solve, and a plan of N steps with a yaw-rate command, or a hover safe plan.
#pragma once

#include <edgefly/common/types.hpp>
#include <edgefly/mpc/params.hpp>
#include <edgefly/mpc/problem.hpp>
#include <edgefly/mpc/solver.hpp>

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
  const Result& step(const OdometrySample& odom, const ReferencePreview& ref, TimeNs now_ns, double delay_s);

  /// Forgets the warm start and the history of sent plans.
  void reset();

  /// Records that input u (yaw rate 0) has been applied from start_ns on, e.g. the command a vehicle
  /// flies at start-up; it becomes u_{-1} and the delay-compensation input until a plan is sent.
  void seed_sent_input(const InputVec& u, TimeNs start_ns);

  /// Forward prediction used by delay compensation: integrates the model from x (state at from_ns,
  /// yaw yaw_rad) to to_ns with the inputs of the plans already returned (hover before the first).
  /// Returns the state; *yaw_rad is advanced with the commanded yaw rates.
  StateVec predict(const StateVec& x, double* yaw_rad, TimeNs from_ns, TimeNs to_ns) const;

  const Params& params() const { return params_; }
  const ProblemData& problem() const { return data_; }  // the last problem solved
  Solver& solver() { return *solver_; }

 private:
  struct SentPlan {
    TimeNs start_ns = 0;
    std::vector<PlanStep> steps;  // N, preallocated
  };
  /// The sent input applying at t_ns (latest plan started at or before t_ns), or null if none.
  const PlanStep* sent_input_at(TimeNs t_ns, TimeNs* step_end_ns) const;
  void fill_references(const ReferencePreview& ref, TimeNs plan_start_ns, double yaw_rad, double* yaw_rate_cmd);
  void safe_plan(const char* reason);
  void remember_plan();

  Params params_;
  ProblemData data_;
  std::unique_ptr<Solver> solver_;
  Result result_;
  std::vector<SentPlan> sent_;  // ring of the last plans, enough to cover delay.max_s
  int sent_head_ = 0;           // index of the newest
  int sent_count_ = 0;
  bool have_previous_ = false;
  TimeNs previous_start_ns_ = 0;
};

}  // namespace edgefly::mpc
