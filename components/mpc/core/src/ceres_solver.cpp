// Ceres multiple-shooting backend with an augmented Lagrangian on the defects. See ceres_solver.hpp.
#include <edgefly/mpc/ceres_dynamics_defect.hpp>
#include <edgefly/mpc/ceres_input_terms.hpp>
#include <edgefly/mpc/ceres_solver.hpp>
#include <edgefly/mpc/ceres_state_cost.hpp>

#include <ceres/problem.h>
#include <ceres/solver.h>

#ifdef __GLIBC__
#include <malloc.h>
#endif

#include <algorithm>
#include <cmath>

namespace edgefly::mpc {
namespace {

std::size_t idx(int k) { return static_cast<std::size_t>(k); }

constexpr double kDampedTrustRegionRadius = 1e8;  // initial LM radius of the outer iterations after the first

}  // namespace

CeresSolver::CeresSolver(const Params& p)
    : n_(p.horizon_steps),
      dt_s_(p.dt_s),
      max_iterations_(p.max_iterations),
      outer_iterations_(p.ceres_outer_iterations),
      tolerance_(p.ceres_defect_tolerance),
      gradient_tolerance_(p.ceres_gradient_tolerance),
      mu_(p.ceres_penalty),
      model_(Model::from(p)),
      x_ref_(idx(n_ + 1), StateVec::Zero()),
      u_ref_(idx(n_), InputVec::Zero()),
      lambda_(idx(n_), StateVec::Zero()),
      x_(idx(n_ + 1), StateVec::Zero()),
      u_(idx(n_), InputVec::Zero()) {
#ifdef __GLIBC__
  // Every Solve allocates and frees its Jacobian, normal equations and factor (Ceres 2.1 keeps no
  // state between Solve calls). With glibc's default 128 KiB trim threshold the freed heap top is
  // given back to the kernel after each Solve and page-faulted in again by the next one: about 1 ms
  // per solve at N = 100 (measured). Keeping a top pad makes the heap retain those pages. This is a
  // process-wide allocator setting (RSS stays up to kHeapTopPad higher), made only by this backend.
  constexpr int kHeapTopPad = 16 << 20;
  mallopt(M_TOP_PAD, kHeapTopPad);
#endif
  problem_ = std::make_unique<ceres::Problem>();
  ceres::Problem& pr = *problem_;
  for (int k = 0; k <= n_; ++k) pr.AddParameterBlock(x_[idx(k)].data(), kNx);
  for (int k = 0; k < n_; ++k) pr.AddParameterBlock(u_[idx(k)].data(), kNu);
  pr.AddParameterBlock(u_prev_.data(), kNu);
  pr.SetParameterBlockConstant(x_[0].data());
  pr.SetParameterBlockConstant(u_prev_.data());
  for (int k = 0; k < n_; ++k) {
    double* uk = u_[idx(k)].data();
    double* u_before = k == 0 ? u_prev_.data() : u_[idx(k - 1)].data();
    pr.AddResidualBlock(new StateCost(&x_ref_[idx(k + 1)], &sqrt_qx_), nullptr, x_[idx(k + 1)].data());
    pr.AddResidualBlock(new InputTerms(&u_ref_[idx(k)], &sqrt_qu_, &sqrt_qdu_), nullptr, uk, u_before);
    pr.AddResidualBlock(new DynamicsDefect(&model_, dt_s_, &mu_, &lambda_[idx(k)]), nullptr, x_[idx(k)].data(),
                        uk, x_[idx(k + 1)].data());
  }
  bounds_min_ << p.thrust_min_mps2, -p.max_tilt_rad, -p.max_tilt_rad;
  bounds_max_ << p.thrust_max_mps2, p.max_tilt_rad, p.max_tilt_rad;
  for (int k = 0; k < n_; ++k)
    for (int i = 0; i < kNu; ++i) {
      pr.SetParameterLowerBound(u_[idx(k)].data(), i, bounds_min_[i]);
      pr.SetParameterUpperBound(u_[idx(k)].data(), i, bounds_max_[i]);
    }
}

CeresSolver::~CeresSolver() = default;

void CeresSolver::set_bounds(const ProblemData& data) {
  if (data.u_min == bounds_min_ && data.u_max == bounds_max_) return;
  bounds_min_ = data.u_min;
  bounds_max_ = data.u_max;
  for (int k = 0; k < n_; ++k)
    for (int i = 0; i < kNu; ++i) {
      problem_->SetParameterLowerBound(u_[idx(k)].data(), i, bounds_min_[i]);
      problem_->SetParameterUpperBound(u_[idx(k)].data(), i, bounds_max_[i]);
    }
}

void CeresSolver::shift(int steps) {
  if (steps <= 0) return;
  if (steps >= n_) {
    seed_hover_ = true;
    return;
  }
  for (int k = 0; k < n_; ++k) {
    const int src = std::min(k + steps, n_ - 1);
    u_[idx(k)] = u_[idx(src)];
    lambda_[idx(k)] = lambda_[idx(src)];
  }
  for (int k = 0; k <= n_; ++k) x_[idx(k)] = x_[idx(std::min(k + steps, n_))];
}

void CeresSolver::set_warm_start(const std::vector<StateVec>& x, const std::vector<InputVec>& u) {
  for (int k = 0; k < n_; ++k) u_[idx(k)] = u[idx(k)];
  for (int k = 0; k <= n_; ++k) x_[idx(k)] = x[idx(k)];
  for (auto& l : lambda_) l.setZero();
  seed_hover_ = false;
}

SolveStats CeresSolver::solve(const ProblemData& data) {
  SolveStats stats;
  // Copy the data the residuals point to (no reallocation: sizes are fixed).
  model_ = data.model;
  sqrt_qx_ = data.q_x.cwiseSqrt();
  sqrt_qu_ = data.q_u.cwiseSqrt();
  sqrt_qdu_ = data.q_du.cwiseSqrt();
  for (int k = 0; k <= n_; ++k) x_ref_[idx(k)] = data.x_ref[idx(k)];
  for (int k = 0; k < n_; ++k) u_ref_[idx(k)] = data.u_ref[idx(k)];
  u_prev_ = data.u_prev;
  set_bounds(data);
  if (seed_hover_) {
    const InputVec hover = data.hover_input().cwiseMax(data.u_min).cwiseMin(data.u_max);
    x_[0] = data.x0;
    for (int k = 0; k < n_; ++k) {
      u_[idx(k)] = hover;
      x_[idx(k + 1)] = model_.step(x_[idx(k)], hover, dt_s_);
      lambda_[idx(k)].setZero();
    }
    seed_hover_ = false;
  }
  x_[0] = data.x0;
  for (auto& u : u_) u = u.cwiseMax(data.u_min).cwiseMin(data.u_max);  // Ceres needs a feasible start

  ceres::Solver::Options options;
  options.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  options.minimizer_type = ceres::TRUST_REGION;
  options.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  // Ceres 2.1 resets the trust region every Solve. The first Solve of a step starts it at its maximum
  // so that LM begins as Gauss-Newton from the warm start (damping only after a rejected step): with
  // 1e8 the steps were still damped, 5 LM iterations per steady-tracking step instead of 3. Further
  // outer (multiplier) iterations only happen when the first Solve left defects, in practice on
  // saturated transients; there the damped start (1e8) is kept: undamped, the steps that Ceres clips
  // to the input bounds left 3.6x larger defects (measured, docs/mpc.md).
  options.initial_trust_region_radius = options.max_trust_region_radius;
  options.max_num_iterations = max_iterations_;
  options.function_tolerance = 1e-12;
  // Stop as soon as an accepted step leaves the projected gradient of the augmented-Lagrangian
  // objective below ceres_gradient_tolerance. Without it the steady step ended on the function
  // tolerance, which Ceres only tests on the *next* step and then discards that step: a third linear
  // solve per step that did not change the plan (circle, N = 100: max |gradient| 2.3e-7..2.8e-7 after
  // the second step, 2 after the first; measured, docs/mpc.md).
  options.gradient_tolerance = gradient_tolerance_;
  options.parameter_tolerance = 1e-10;
  // No Jacobi column scaling: the first Solve is Gauss-Newton (radius at its maximum), where the
  // scaling does not change the step, and it costs a pass over the Jacobian per evaluation (measured:
  // same plans, defects and iteration counts in both benchmark scenarios at N = 20..200, ~3% faster).
  // Not changed: the line search Ceres runs along every step of a bounded problem evaluates the
  // Jacobian at the trial point (CUBIC interpolation); QUADRATIC would skip that (~5% faster) but
  // changed the saturated transients (N = 20: first-input error max 9.6e-4 -> 3.1, docs/mpc.md).
  options.jacobi_scaling = false;
  options.num_threads = 1;
  options.logging_type = ceres::SILENT;
  options.minimizer_progress_to_stdout = false;

  linear_solves_ = 0;
  bool usable = true, last_converged = false;
  double defect = 0.0;
  for (int outer = 0; outer < outer_iterations_; ++outer) {
    ceres::Solver::Summary summary;
    if (outer > 0) options.initial_trust_region_radius = kDampedTrustRegionRadius;
    ceres::Solve(options, problem_.get(), &summary);
    stats.iterations += summary.num_successful_steps + summary.num_unsuccessful_steps;
    linear_solves_ += summary.num_linear_solves;
    if (!summary.IsSolutionUsable()) {
      usable = false;
      break;
    }
    last_converged = summary.termination_type == ceres::CONVERGENCE;
    defect = 0.0;
    for (int k = 0; k < n_; ++k) {
      const StateVec c = model_.step(x_[idx(k)], u_[idx(k)], dt_s_) - x_[idx(k + 1)];
      lambda_[idx(k)] += mu_ * c;  // first-order multiplier update of the augmented Lagrangian
      defect = std::max(defect, c.cwiseAbs().maxCoeff());
    }
    if (defect < tolerance_) break;
  }
  stats.max_defect = defect;
  stats.cost = trajectory_cost(data, x_, u_);
  stats.converged = usable && last_converged && defect < tolerance_;
  bool finite = usable && std::isfinite(stats.cost) && std::isfinite(defect);
  for (int k = 0; k < n_ && finite; ++k) finite = u_[idx(k)].allFinite() && x_[idx(k + 1)].allFinite();
  for (auto& l : lambda_)
    if (!l.allFinite()) l.setZero();
  stats.usable = finite;
  return stats;
}

}  // namespace edgefly::mpc
