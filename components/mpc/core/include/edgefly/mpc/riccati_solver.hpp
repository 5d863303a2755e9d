// "riccati" backend: Gauss-Newton SQP in multiple-shooting form. Each iteration linearises the
// Euler model about the current trajectory and solves the box-constrained QP exactly with a
// primal-dual active-set method (PDAS) whose every iteration is one Riccati recursion over the free
// inputs; then an Armijo line search on the l1 merit  J + nu * sum |defects|  takes the step.
// The QP state is augmented with the previous input (z_k = [x_k; u_{k-1}]) so the input-rate term of
// Eq. 2 stays stage-wise. All storage is sized at construction: solve() never allocates.
// Converged when a step and the defects are below tolerance, or, after a full step of a settled QP
// with the defects below tolerance, when the KKT residual at the new iterate (kkt_residual) is below
// tolerance * min(2 q_u): that skips the iteration that would only confirm convergence.
// Scheme "rti" (real-time iteration): exactly one such SQP iteration per solve from the shifted warm
// start; the iterate is then linearised once more and its KKT residual reported (SolveStats), and the
// solve counts as converged only when that residual and the defects pass the test above. A cold start
// (the hover seed: first solve, after reset()) is iterated to tolerance, as in "sqp".
#pragma once

#include <edgefly/mpc/solver.hpp>

#include <array>
#include <vector>

namespace edgefly::mpc {

class RiccatiSolver final : public Solver {
 public:
  explicit RiccatiSolver(const Params& params);

  SolveStats solve(const ProblemData& data) override;
  void shift(int steps) override;
  void reset() override { seed_hover_ = true; }
  void set_warm_start(const std::vector<StateVec>& x, const std::vector<InputVec>& u) override;
  const std::vector<InputVec>& inputs() const override { return u_; }
  const std::vector<StateVec>& states() const override { return x_; }
  const char* name() const override { return "riccati"; }

  /// Overrides the iteration limit and tolerance and iterates to it (scheme sqp, whatever params
  /// said), e.g. for a fully converged reference solve.
  void set_limits(int max_iterations, double tolerance) {
    max_iterations_ = max_iterations;
    tolerance_ = tolerance;
    rti_ = false;
  }
  /// Active bound of input i at step k after the last solve: -1 lower, 0 free, +1 upper.
  int active(int k, int i) const { return active_[static_cast<std::size_t>(k)][static_cast<std::size_t>(i)]; }

 private:
  using Mat38 = Eigen::Matrix<double, kNu, kNx>;
  using Mat33 = Eigen::Matrix<double, kNu, kNu>;
  using Mat83 = Eigen::Matrix<double, kNx, kNu>;

  struct Stage {
    StateMat A;     // dx_{k+1}/dx_k
    InputMat B;     // dx_{k+1}/du_k
    StateVec d;     // defect F(x_k, u_k) - x_{k+1}
    Mat38 Kx;       // policy du = Kx dx + Kw du_{k-1} + kff
    Mat33 Kw;
    InputVec kff;
    StateVec dx;    // QP step of x_k
    InputVec du;    // QP step of u_k
    StateVec lam;   // QP multiplier of the dynamics x_{k+1} = F(x_k, u_k)
    InputVec gu;    // QP gradient w.r.t. u_k at the QP solution (bound multipliers)
    // Curvature of lam' F (exact Lagrangian Hessian): the thrust-attitude coupling of Eq. 1.
    Eigen::Matrix2d H_att = Eigen::Matrix2d::Zero();  // d2/d(phi, theta)^2
    Eigen::Vector2d L_ta = Eigen::Vector2d::Zero();    // d2/dT d(phi, theta)
  };

  /// Linearises at (x_, u_): fills A, B, d and (exact) the Lagrangian curvature; returns max |d|.
  double linearise(const ProblemData& data, bool exact_hessian);
  /// Solves the QP with PDAS; returns the number of Riccati passes. Leaves dx, du, lam in stages_.
  int solve_qp(const ProblemData& data, bool* converged, bool* positive_definite);
  /// One Riccati recursion + rollout + adjoint on the current working set; false if a reduced
  /// Hessian block was not positive definite.
  bool riccati_pass(const ProblemData& data);
  /// Eq. 2 cost and defect l1 norm / max of a trajectory.
  void evaluate(const ProblemData& data, const std::vector<StateVec>& x, const std::vector<InputVec>& u,
                double* cost, double* defect_l1, double* defect_max) const;
  /// KKT residual of the current iterate with the current linearisation: the largest |projected
  /// Lagrangian gradient| w.r.t. the inputs for the multipliers that make it stationary in the states.
  double kkt_residual(const ProblemData& data) const;
  void seed(const ProblemData& data);
  void clear_curvature();

  int n_;
  double dt_s_;
  int max_iterations_;
  double tolerance_;
  int qp_max_iterations_;
  bool rti_;  // scheme rti: one SQP iteration per solve, then the KKT residual of the result
  bool seed_hover_ = true;
  std::vector<StateVec> x_, x_try_;
  std::vector<InputVec> u_, u_try_;
  std::vector<Stage> stages_;
  std::vector<std::array<signed char, kNu>> active_;  // PDAS working set, kept across solves
};

}  // namespace edgefly::mpc
