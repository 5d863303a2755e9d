// The interface of the MPC optimisers ("riccati" and "ceres"): each keeps its own warm start
// (states and inputs over the horizon), solves ProblemData, and exposes the solution.
#pragma once

#include <edgefly/mpc/params.hpp>
#include <edgefly/mpc/problem.hpp>

#include <limits>
#include <memory>
#include <vector>

namespace edgefly::mpc {

struct SolveStats {
  int iterations = 0;       // riccati: SQP iterations; ceres: LM iterations summed over Solve calls
  bool converged = false;   // tolerance met (else the iteration limit stopped it)
  bool usable = false;      // finite, within bounds, solver reported success
  double cost = 0.0;        // Eq. 2 cost of the returned plan
  double max_defect = 0.0;  // max |F(x_k, u_k) - x_{k+1}| of the returned trajectory
  int qp_iterations = 0;    // riccati: active-set iterations (Riccati passes) in total
  bool cold_start = false;  // riccati: solved from the hover seed (first solve, after reset()), not a warm start
  // ---- riccati: where the time goes (counts over the whole solve, wall time of each phase)
  int qp_solves = 0;                // QPs solved: one per SQP iteration plus the Gauss-Newton re-solves
  int gauss_newton_resolves = 0;    // QPs re-solved with the Gauss-Newton Hessian (indefinite / no descent)
  int qp_unsettled = 0;             // QPs whose active set did not settle within qp_max_iterations
  int line_search_backtracks = 0;   // step halvings of the line search, all iterations
  double linearise_us = 0.0;        // [us] linearisations (+ KKT tests)
  double qp_us = 0.0;               // [us] Riccati passes and active-set updates
  double line_search_us = 0.0;      // [us] trial-point evaluations and the merit
  // riccati: KKT residual (largest projected Lagrangian input gradient, kkt_residual()) of the returned
  // plan at the linearisation it ends with; NaN when the solve ended without computing it.
  double kkt_residual = std::numeric_limits<double>::quiet_NaN();
};

class Solver {
 public:
  virtual ~Solver() = default;
  /// Solves from the current warm start. Allocation-free for "riccati".
  virtual SolveStats solve(const ProblemData& data) = 0;
  /// Warm start for a problem `steps` dt later: drop the first steps, repeat the last input.
  virtual void shift(int steps) = 0;
  /// Re-seeds the warm start at the next solve: hover inputs, states rolled out from x0.
  virtual void reset() = 0;
  /// Replaces the warm start (x: N+1 states, u: N inputs; sizes must match the horizon).
  virtual void set_warm_start(const std::vector<StateVec>& x, const std::vector<InputVec>& u) = 0;
  virtual const std::vector<InputVec>& inputs() const = 0;  // N entries
  virtual const std::vector<StateVec>& states() const = 0;  // N+1 entries, states()[0] = x0
  virtual const char* name() const = 0;
};

/// Builds the backend chosen by params.solver (params must be valid).
std::unique_ptr<Solver> make_solver(const Params& params);

}  // namespace edgefly::mpc
