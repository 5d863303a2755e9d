// "ceres" backend: the same optimal control problem as a Ceres multiple-shooting least-squares
// problem. Parameter blocks x_1..x_N, u_0..u_{N-1} (x_0 and u_{-1} constant blocks); residuals for
// the state term and the input + input-rate terms of Eq. 2 and for the dynamics defects as an augmented
// Lagrangian (outer loop updates the multipliers); input bounds through Ceres parameter bounds.
// The Problem is built once and reused: each solve copies x0 / references into storage the cost
// functions point to and warm-starts the parameter blocks.
#pragma once

#include <edgefly/mpc/solver.hpp>

#include <memory>
#include <vector>

namespace ceres {
class Problem;
}

namespace edgefly::mpc {

class CeresSolver final : public Solver {
 public:
  explicit CeresSolver(const Params& params);
  ~CeresSolver() override;

  SolveStats solve(const ProblemData& data) override;
  void shift(int steps) override;
  void reset() override { seed_hover_ = true; }
  void set_warm_start(const std::vector<StateVec>& x, const std::vector<InputVec>& u) override;
  const std::vector<InputVec>& inputs() const override { return u_; }
  const std::vector<StateVec>& states() const override { return x_; }
  const char* name() const override { return "ceres"; }

  /// Linear solves (normal-equation factorisations) of the last solve() over all its Solve calls.
  int linear_solves() const { return linear_solves_; }

  /// Overrides limits (e.g. for a hard-converged reference solve: gradient_tolerance defaults to the
  /// strict 1e-12, i.e. LM then ends on the function tolerance).
  void set_limits(int max_iterations, int outer_iterations, double tolerance, double gradient_tolerance = 1e-12) {
    max_iterations_ = max_iterations;
    outer_iterations_ = outer_iterations;
    tolerance_ = tolerance;
    gradient_tolerance_ = gradient_tolerance;
  }

 private:
  void set_bounds(const ProblemData& data);

  int n_;
  double dt_s_;
  int max_iterations_;
  int outer_iterations_;
  double tolerance_;
  double gradient_tolerance_;
  double mu_;
  bool seed_hover_ = true;
  int linear_solves_ = 0;
  // Storage the residuals point to (sized once; never reallocated).
  Model model_;
  StateVec sqrt_qx_ = StateVec::Zero();
  InputVec sqrt_qu_ = InputVec::Zero();
  InputVec sqrt_qdu_ = InputVec::Zero();
  std::vector<StateVec> x_ref_;
  std::vector<InputVec> u_ref_;
  std::vector<StateVec> lambda_;
  std::vector<StateVec> x_;  // parameter blocks; x_[0] constant
  std::vector<InputVec> u_;
  InputVec u_prev_ = InputVec::Zero();  // constant block
  InputVec bounds_min_ = InputVec::Zero(), bounds_max_ = InputVec::Zero();
  std::unique_ptr<ceres::Problem> problem_;
};

}  // namespace edgefly::mpc
