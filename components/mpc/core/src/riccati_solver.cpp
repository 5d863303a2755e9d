// Gauss-Newton SQP with an exact box-constrained QP step (PDAS + Riccati). See riccati_solver.hpp.
#include <edgefly/mpc/riccati_solver.hpp>

#include <Eigen/LU>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

namespace edgefly::mpc {
namespace {

constexpr double kArmijo = 1e-4;    // sufficient-decrease fraction of the merit's slope
constexpr int kMaxBacktracks = 10;  // step 2^-10 at the smallest
constexpr double kNuMargin = 1.2;   // l1 penalty nu above the largest QP multiplier (exactness)

std::size_t idx(int k) { return static_cast<std::size_t>(k); }

using Clock = std::chrono::steady_clock;
double us_since(Clock::time_point t0) { return std::chrono::duration<double, std::micro>(Clock::now() - t0).count(); }


/// A * dx (A's nonzeros: see times_A in model.hpp).
StateVec A_times(const StateMat& A, const StateVec& dx) {
  StateVec out;
  for (int i = 0; i < 3; ++i) {
    out[kPx + i] = A(kPx + i, kPx + i) * dx[kPx + i] + A(kPx + i, kVx + i) * dx[kVx + i];
    out[kVx + i] = A(kVx + i, kVx + i) * dx[kVx + i] + A(kVx + i, kRoll) * dx[kRoll] + A(kVx + i, kPitch) * dx[kPitch];
  }
  out[kRoll] = A(kRoll, kRoll) * dx[kRoll];
  out[kPitch] = A(kPitch, kPitch) * dx[kPitch];
  return out;
}

}  // namespace

RiccatiSolver::RiccatiSolver(const Params& p)
    : n_(p.horizon_steps),
      dt_s_(p.dt_s),
      max_iterations_(p.max_iterations),
      tolerance_(p.tolerance),
      qp_max_iterations_(p.qp_max_iterations),
      rti_(p.scheme == "rti"),
      x_(idx(n_ + 1), StateVec::Zero()),
      x_try_(idx(n_ + 1), StateVec::Zero()),
      u_(idx(n_), InputVec::Zero()),
      u_try_(idx(n_), InputVec::Zero()),
      stages_(idx(n_)),
      active_(idx(n_), {0, 0, 0}) {
  for (Stage& s : stages_) {
    s.A.setIdentity();
    s.B.setZero();
    s.d.setZero();
    s.lam.setZero();
    s.dx.setZero();
    s.du.setZero();
  }
}

void RiccatiSolver::seed(const ProblemData& data) {
  const InputVec hover = data.hover_input().cwiseMax(data.u_min).cwiseMin(data.u_max);
  x_[0] = data.x0;
  for (int k = 0; k < n_; ++k) {
    u_[idx(k)] = hover;
    x_[idx(k + 1)] = data.model.step(x_[idx(k)], hover, dt_s_);
    active_[idx(k)] = {0, 0, 0};
    stages_[idx(k)].lam.setZero();  // first iteration is Gauss-Newton
  }
  seed_hover_ = false;
}

void RiccatiSolver::shift(int steps) {
  if (steps <= 0) return;
  if (steps >= n_) {
    seed_hover_ = true;
    return;
  }
  for (int k = 0; k < n_; ++k) {
    const int src = std::min(k + steps, n_ - 1);
    u_[idx(k)] = u_[idx(src)];
    active_[idx(k)] = active_[idx(src)];
    stages_[idx(k)].lam = stages_[idx(src)].lam;  // multiplier estimates for the first Hessian
  }
  for (int k = 0; k <= n_; ++k) x_[idx(k)] = x_[idx(std::min(k + steps, n_))];
  // States past the old horizon are filled in by the first linearisation's defects (multiple
  // shooting): leaving them at the last state costs one SQP iteration of accuracy only at the tail.
  // (Rolling them out with the repeated last input instead was measured: it shortens the first step
  // in steady tracking but lets the tail drift in transients, +0.7 SQP iterations per step there.)
}

void RiccatiSolver::set_warm_start(const std::vector<StateVec>& x, const std::vector<InputVec>& u) {
  for (int k = 0; k < n_; ++k) u_[idx(k)] = u[idx(k)];
  for (int k = 0; k <= n_; ++k) x_[idx(k)] = x[idx(k)];
  for (auto& a : active_) a = {0, 0, 0};
  for (Stage& s : stages_) s.lam.setZero();
  seed_hover_ = false;
}

void RiccatiSolver::clear_curvature() {
  for (Stage& s : stages_) {
    s.H_att.setZero();
    s.L_ta.setZero();
  }
}

double RiccatiSolver::linearise(const ProblemData& data, bool exact_hessian) {
  double worst = 0.0;
  StateVec f;
  const Model& m = data.model;
  for (int k = 0; k < n_; ++k) {
    Stage& s = stages_[idx(k)];
    data.model.step_jacobians(x_[idx(k)], u_[idx(k)], dt_s_, &f, &s.A, &s.B);
    s.d = f - x_[idx(k + 1)];
    worst = std::max(worst, s.d.cwiseAbs().maxCoeff());
    if (!exact_hessian || k == 0) {  // x_0 is fixed: its curvature never enters the QP
      s.H_att.setZero();
      s.L_ta.setZero();
      continue;
    }
    // h = lam_v' dt T w(phi, theta) with w = s Rz [c(phi)s(theta), -s(phi), c(phi)c(theta)]; the
    // multiplier is rotated into the yaw frame once. Gauss-Newton drops this term; with the large
    // multipliers of saturated transients that makes the SQP converge only linearly.
    const Eigen::Vector3d mu_W = dt_s_ * m.thrust_scale * s.lam.segment<3>(kVx);
    const Eigen::Vector3d mu(m.cos_yaw * mu_W.x() + m.sin_yaw * mu_W.y(),
                             -m.sin_yaw * mu_W.x() + m.cos_yaw * mu_W.y(), mu_W.z());
    const double cphi = std::cos(x_[idx(k)][kRoll]), sphi = std::sin(x_[idx(k)][kRoll]);
    const double cth = std::cos(x_[idx(k)][kPitch]), sth = std::sin(x_[idx(k)][kPitch]);
    const double T = u_[idx(k)][kThrust];
    const double g_p = mu.dot(Eigen::Vector3d(-sphi * sth, -cphi, -sphi * cth));
    const double g_t = mu.dot(Eigen::Vector3d(cphi * cth, 0.0, -cphi * sth));
    const double g_pp = mu.dot(Eigen::Vector3d(-cphi * sth, sphi, -cphi * cth));
    const double g_pt = mu.dot(Eigen::Vector3d(-sphi * cth, 0.0, sphi * sth));
    const double g_tt = mu.dot(Eigen::Vector3d(-cphi * sth, 0.0, -cphi * cth));
    s.H_att << T * g_pp, T * g_pt, T * g_pt, T * g_tt;
    s.L_ta << g_p, g_t;
  }
  return worst;
}

void RiccatiSolver::evaluate(const ProblemData& data, const std::vector<StateVec>& x,
                             const std::vector<InputVec>& u, double* cost, double* defect_l1,
                             double* defect_max) const {
  double c = 0.0, l1 = 0.0, mx = 0.0;
  for (int k = 0; k < n_; ++k) {
    const StateVec ex = x[idx(k + 1)] - data.x_ref[idx(k + 1)];
    const InputVec eu = u[idx(k)] - data.u_ref[idx(k)];
    const InputVec edu = u[idx(k)] - (k == 0 ? data.u_prev : u[idx(k - 1)]);
    c += ex.dot(data.q_x.cwiseProduct(ex)) + eu.dot(data.q_u.cwiseProduct(eu)) +
         edu.dot(data.q_du.cwiseProduct(edu));
    const StateVec def = data.model.step(x[idx(k)], u[idx(k)], dt_s_) - x[idx(k + 1)];
    l1 += def.cwiseAbs().sum();
    mx = std::max(mx, def.cwiseAbs().maxCoeff());
  }
  *cost = c;
  *defect_l1 = l1;
  *defect_max = mx;
}

// One Riccati recursion of the QP in dz_k = [dx_k; du_{k-1}], du_k, with the inputs in the working
// set fixed at their bounds (du_i = bound_i - u_i), then the forward rollout and the adjoint sweep
// that yields the dynamics multipliers and the gradient w.r.t. every input (bound multipliers).
bool RiccatiSolver::riccati_pass(const ProblemData& data) {
  bool positive_definite = true;
  const StateVec Wx = 2.0 * data.q_x;  // Hessians of Eq. 2 (diagonal)
  const InputVec Wu = 2.0 * data.q_u;
  const InputVec Wdu = 2.0 * data.q_du;

  // Cost-to-go V(dx, dw) = 1/2 [dx; dw]' [Pxx Pxw; Pxw' Pww] [dx; dw] + px' dx + pw' dw.
  StateMat Pxx = Wx.asDiagonal();
  Mat83 Pxw = Mat83::Zero();
  Mat33 Pww = Mat33::Zero();
  StateVec px = Wx.cwiseProduct(x_[idx(n_)] - data.x_ref[idx(n_)]);
  InputVec pw = InputVec::Zero();

  for (int k = n_ - 1; k >= 0; --k) {
    Stage& s = stages_[idx(k)];
    const InputVec& u = u_[idx(k)];
    const InputVec& u_prev = k == 0 ? data.u_prev : u_[idx(k - 1)];

    // Products with A and B use their sparsity (times_A, A_transpose_times, times_B,
    // B_transpose_times); the small dense ones are coefficient-based lazy products (Eigen's GEMM
    // path is several times slower at these sizes).
    const StateVec g = Pxx.lazyProduct(s.d) + px;
    const StateMat PA = times_A<kNx>(Pxx, s.A);
    const Mat83 PB = times_B<kNx>(Pxx, s.B);
    const Mat38 PxwT = Pxw.transpose();
    Mat38 Qux = B_transpose_times<kNx>(s.B, PA) + times_A<kNu>(PxwT, s.A);
    Qux.block<1, 2>(kThrust, kRoll) += s.L_ta.transpose();
    const Mat33 BtPxw = B_transpose_times<kNu>(s.B, Pxw);
    Mat33 Quu = B_transpose_times<kNu>(s.B, PB) + BtPxw + BtPxw.transpose() + Pww;
    Quu.diagonal() += Wu + Wdu;
    InputVec qu = B_transpose_times<1>(s.B, g) + PxwT.lazyProduct(s.d) + pw;
    qu += Wu.cwiseProduct(u - data.u_ref[idx(k)]) + Wdu.cwiseProduct(u - u_prev);
    // Cross terms with dw = du_{k-1}: Quw = -Wdu, Qww = Wdu, qw = -Wdu (u - u_prev).

    // Policy with the working set fixed: M du = rhs, M = Quu on the free rows/columns, I on fixed.
    Mat33 M = Quu;
    InputVec rhs_k = -qu;
    Mat38 rhs_x = -Qux;
    Mat33 rhs_w = Wdu.asDiagonal();  // -Quw
    const auto& act = active_[idx(k)];
    for (int i = 0; i < kNu; ++i) {
      if (act[static_cast<std::size_t>(i)] == 0) continue;
      const double c = (act[static_cast<std::size_t>(i)] < 0 ? data.u_min[i] : data.u_max[i]) - u[i];
      for (int j = 0; j < kNu; ++j) {
        if (act[static_cast<std::size_t>(j)] == 0) rhs_k[j] -= Quu(j, i) * c;
        M(i, j) = 0.0;
        M(j, i) = 0.0;
      }
      M(i, i) = 1.0;
      rhs_k[i] = c;
      rhs_x.row(i).setZero();
      rhs_w.row(i).setZero();
    }
    // M is 3x3 and symmetric: positive definite iff its leading principal minors are positive
    // (Sylvester; what an LLT would check), and the closed-form inverse does the solves.
    const double m0 = M(0, 0), m1 = M(0, 0) * M(1, 1) - M(0, 1) * M(1, 0);
    const double det = M.determinant();
    if (!(m0 > 0.0 && m1 > 0.0 && det > 0.0)) positive_definite = false;
    const Mat33 Minv = M.inverse();
    s.kff = Minv.lazyProduct(rhs_k);
    s.Kx = Minv.lazyProduct(rhs_x);
    s.Kw = Minv.lazyProduct(rhs_w);
    if (k == 0) break;  // dz_0 = 0: V_0 is not needed

    // V_k under the policy. On the free rows M K = -Q_u. and the fixed rows of K are zero, so
    // K' (Q_u. + Quu K) = 0 and K' (qu + Quu kff) = 0: the general affine-policy update
    // Q.. + K'Q_u. + Q_u.'K + K'Quu K reduces exactly to Q.. + Q_u.' K (and p = q + Q_u.' kff).
    StateMat Qxx = A_transpose_times<kNx>(s.A, PA);
    Qxx.diagonal() += Wx;
    Qxx.block<2, 2>(kRoll, kRoll) += s.H_att;
    const StateVec qx = A_transpose_times<1>(s.A, g) + Wx.cwiseProduct(x_[idx(k)] - data.x_ref[idx(k)]);
    const StateMat QK = Qux.transpose().lazyProduct(s.Kx);
    for (int j = 0; j < kNx; ++j)  // symmetric: upper triangle, mirrored
      for (int i = 0; i <= j; ++i) Pxx(i, j) = Pxx(j, i) = Qxx(i, j) + QK(i, j);
    Pxw = Qux.transpose().lazyProduct(s.Kw);
    for (int j = 0; j < kNu; ++j)  // Pww = Wdu - Wdu Kw (Quw = -Wdu), symmetric
      for (int i = 0; i <= j; ++i) Pww(i, j) = Pww(j, i) = (i == j ? Wdu[i] : 0.0) - Wdu[i] * s.Kw(i, j);
    px = qx + Qux.transpose().lazyProduct(s.kff);
    pw = -Wdu.cwiseProduct(u - u_prev + s.kff);
  }

  // Forward rollout of the linear dynamics.
  StateVec dx = StateVec::Zero();
  InputVec dw = InputVec::Zero();
  for (int k = 0; k < n_; ++k) {
    Stage& s = stages_[idx(k)];
    s.dx = dx;
    s.du = s.Kx.lazyProduct(dx) + s.Kw.lazyProduct(dw) + s.kff;
    const auto& act = active_[idx(k)];
    for (int i = 0; i < kNu; ++i)  // exact bound values (no rounding through the solve)
      if (act[static_cast<std::size_t>(i)] != 0)
        s.du[i] = (act[static_cast<std::size_t>(i)] < 0 ? data.u_min[i] : data.u_max[i]) - u_[idx(k)][i];
    dx = A_times(s.A, dx) + B_times(s.B, s.du) + s.d;  // A_times / B_times build a new vector: no aliasing
    dw = s.du;
  }
  const StateVec dx_n = dx;

  // Adjoint sweep at the QP solution: lam_{k} = dJ/dx_k + A_k' lam_{k+1}; gu_k = dJ/du_k + B_k' lam_{k+1}.
  StateVec lam = Wx.cwiseProduct(x_[idx(n_)] + dx_n - data.x_ref[idx(n_)]);
  for (int k = n_ - 1; k >= 0; --k) {
    Stage& s = stages_[idx(k)];
    const InputVec un = u_[idx(k)] + s.du;
    const InputVec un_prev = k == 0 ? data.u_prev : InputVec(u_[idx(k - 1)] + stages_[idx(k - 1)].du);
    InputVec gJ = Wu.cwiseProduct(un - data.u_ref[idx(k)]) + Wdu.cwiseProduct(un - un_prev);
    if (k + 1 < n_) gJ -= Wdu.cwiseProduct(u_[idx(k + 1)] + stages_[idx(k + 1)].du - un);
    gJ[kThrust] += s.L_ta.dot(s.dx.segment<2>(kRoll));
    s.gu = gJ + B_transpose_times<1>(s.B, lam);
    s.lam = lam;  // multiplier of x_{k+1} = F(x_k, u_k): bounds the merit's penalty nu
    if (k >= 1) {
      StateVec gx = Wx.cwiseProduct(x_[idx(k)] + s.dx - data.x_ref[idx(k)]);
      gx.segment<2>(kRoll) += s.H_att * s.dx.segment<2>(kRoll) + s.L_ta * s.du[kThrust];
      lam = gx + A_transpose_times<1>(s.A, lam);  // builds a new vector: no aliasing
    }
  }
  return positive_definite;
}

double RiccatiSolver::kkt_residual(const ProblemData& data) const {
  const StateVec Wx = 2.0 * data.q_x;
  const InputVec Wu = 2.0 * data.q_u;
  const InputVec Wdu = 2.0 * data.q_du;
  // Multipliers that make the Lagrangian stationary in every state (adjoint sweep with the Jacobians
  // of the current linearisation); what remains is the gradient w.r.t. the inputs.
  StateVec lam = Wx.cwiseProduct(x_[idx(n_)] - data.x_ref[idx(n_)]);
  double worst = 0.0;
  for (int k = n_ - 1; k >= 0; --k) {
    const Stage& s = stages_[idx(k)];
    const InputVec& u = u_[idx(k)];
    const InputVec& u_prev = k == 0 ? data.u_prev : u_[idx(k - 1)];
    InputVec g = Wu.cwiseProduct(u - data.u_ref[idx(k)]) + Wdu.cwiseProduct(u - u_prev);
    if (k + 1 < n_) g -= Wdu.cwiseProduct(u_[idx(k + 1)] - u);
    g += B_transpose_times<1>(s.B, lam);
    for (int i = 0; i < kNu; ++i) {
      double gi = g[i];
      if (u[i] <= data.u_min[i]) gi = std::min(gi, 0.0);  // at the lower bound: may only move up
      if (u[i] >= data.u_max[i]) gi = std::max(gi, 0.0);  // at the upper bound: may only move down
      worst = std::max(worst, std::abs(gi));
    }
    if (k >= 1) lam = Wx.cwiseProduct(x_[idx(k)] - data.x_ref[idx(k)]) + A_transpose_times<1>(s.A, lam);
  }
  return worst;
}

int RiccatiSolver::solve_qp(const ProblemData& data, bool* converged, bool* positive_definite) {
  *converged = false;
  *positive_definite = true;
  int passes = 0;
  for (int it = 0; it < qp_max_iterations_; ++it) {
    ++passes;
    if (!riccati_pass(data)) {
      *positive_definite = false;
      return passes;
    }
    // PDAS update: keep a bound active while its multiplier has the KKT sign; activate a free input
    // whose QP value leaves the box.
    bool changed = false;
    for (int k = 0; k < n_; ++k) {
      const Stage& s = stages_[idx(k)];
      auto& act = active_[idx(k)];
      for (int i = 0; i < kNu; ++i) {
        auto& a = act[static_cast<std::size_t>(i)];
        const double un = u_[idx(k)][i] + s.du[i];
        const double margin = 1e-12 * (1.0 + std::abs(data.u_max[i]));
        signed char next = a;
        if (a < 0) {
          if (s.gu[i] < 0.0) next = 0;  // the cost decreases upward: release
        } else if (a > 0) {
          if (s.gu[i] > 0.0) next = 0;
        } else if (un < data.u_min[i] - margin) {
          next = -1;
        } else if (un > data.u_max[i] + margin) {
          next = 1;
        }
        if (next != a) {
          a = next;
          changed = true;
        }
      }
    }
    if (!changed) {
      *converged = true;
      return passes;
    }
  }
  // Not identified within the limit: re-solve on the last working set and project into the box so
  // that the SQP iterate stays feasible (the next SQP iteration continues from there).
  *positive_definite = riccati_pass(data);
  ++passes;
  for (int k = 0; k < n_; ++k) {
    Stage& s = stages_[idx(k)];
    s.du = (u_[idx(k)] + s.du).cwiseMax(data.u_min).cwiseMin(data.u_max) - u_[idx(k)];
  }
  return passes;
}

SolveStats RiccatiSolver::solve(const ProblemData& data) {
  SolveStats stats;
  // A cold start (first solve, or after reset()) has no warm start worth one iteration: it is
  // iterated to tolerance in both schemes.
  stats.cold_start = seed_hover_;
  const bool one_iteration = rti_ && !stats.cold_start;
  if (seed_hover_) seed(data);
  x_[0] = data.x0;
  for (auto& u : u_) u = u.cwiseMax(data.u_min).cwiseMin(data.u_max);

  const StateVec Wx = 2.0 * data.q_x;
  const InputVec Wu = 2.0 * data.q_u;
  const InputVec Wdu = 2.0 * data.q_du;
  double nu = 0.0;
  double cost = 0.0, l1 = 0.0, dmax = 0.0;
  // The Hessian of Eq. 2 w.r.t. an input is at least 2 q_u (the rate and state terms only add to it),
  // so a Newton step is about |projected gradient| / (2 q_u) at most: measured over the benchmark
  // scenarios, the step after a KKT test was at most 3.8x the residual (<= 5x, the bound below).
  const double kkt_tolerance = tolerance_ * Wu.minCoeff();
  auto t_phase = Clock::now();
  evaluate(data, x_, u_, &cost, &l1, &dmax);
  linearise(data, true);
  stats.linearise_us += us_since(t_phase);
  // One QP (exact Hessian, or Gauss-Newton after clear_curvature()), counted and timed.
  const auto qp = [&](bool* ok, bool* positive_definite) {
    const auto t0 = Clock::now();
    stats.qp_iterations += solve_qp(data, ok, positive_definite);
    ++stats.qp_solves;
    if (!*ok) ++stats.qp_unsettled;
    stats.qp_us += us_since(t0);
  };

  for (int iter = 1; iter <= max_iterations_; ++iter) {
    // Exact Lagrangian Hessian (Newton-type SQP); if it is not positive definite on the free inputs
    // or gives no descent, this iteration falls back to Gauss-Newton (always convex). The
    // linearisation at the current iterate is done (before the loop or at the end of the last iteration).
    bool qp_ok = false, pd = false;
    qp(&qp_ok, &pd);
    if (!pd || !qp_ok) {
      clear_curvature();
      ++stats.gauss_newton_resolves;
      qp(&qp_ok, &pd);
    }
    stats.iterations = iter;

    // Merit slope along the step: grad J . step - nu * ||defects||_1 (the step closes the linearised defects).
    double slope = 0.0, step_max = 0.0, lam_max = 0.0;
    const auto measure = [&]() {
      slope = step_max = lam_max = 0.0;
      for (int k = 0; k < n_; ++k) {
        const Stage& s = stages_[idx(k)];
        const InputVec& u = u_[idx(k)];
        const InputVec& u_prev = k == 0 ? data.u_prev : u_[idx(k - 1)];
        const InputVec du_prev = k == 0 ? InputVec::Zero() : stages_[idx(k - 1)].du;
        const StateVec dx_next = k + 1 < n_ ? stages_[idx(k + 1)].dx
                                            : StateVec(s.A * s.dx + s.B * s.du + s.d);
        slope += Wx.cwiseProduct(x_[idx(k + 1)] - data.x_ref[idx(k + 1)]).dot(dx_next);
        slope += Wu.cwiseProduct(u - data.u_ref[idx(k)]).dot(s.du) +
                 Wdu.cwiseProduct(u - u_prev).dot(s.du - du_prev);
        step_max = std::max({step_max, s.du.cwiseAbs().maxCoeff(), dx_next.cwiseAbs().maxCoeff()});
        lam_max = std::max(lam_max, s.lam.cwiseAbs().maxCoeff());
      }
      nu = std::max(nu, kNuMargin * lam_max);
      slope -= nu * l1;
    };
    measure();
    if (slope >= 0.0 && step_max > tolerance_) {
      // Not a descent direction (indefinite Newton model): take the Gauss-Newton step instead.
      clear_curvature();
      ++stats.gauss_newton_resolves;
      qp(&qp_ok, &pd);
      measure();
    }
    const double merit = cost + nu * l1;
    t_phase = Clock::now();

    // Backtracking line search on the l1 merit.
    double alpha = 1.0, c_try = 0.0, l1_try = 0.0, dmax_try = 0.0;
    for (int bt = 0; bt <= kMaxBacktracks; ++bt) {
      x_try_[0] = data.x0;
      for (int k = 0; k < n_; ++k) {
        const Stage& s = stages_[idx(k)];
        u_try_[idx(k)] = u_[idx(k)] + alpha * s.du;
        const StateVec dx_next = k + 1 < n_ ? stages_[idx(k + 1)].dx
                                            : StateVec(s.A * s.dx + s.B * s.du + s.d);
        x_try_[idx(k + 1)] = x_[idx(k + 1)] + alpha * dx_next;
      }
      evaluate(data, x_try_, u_try_, &c_try, &l1_try, &dmax_try);
      if (std::isfinite(c_try) && c_try + nu * l1_try <= merit + kArmijo * alpha * std::min(slope, 0.0)) break;
      if (bt < kMaxBacktracks) {
        alpha *= 0.5;
        ++stats.line_search_backtracks;
      }
    }
    // Accept (the smallest step too: the merit model can be off far from the solution).
    for (int k = 0; k < n_; ++k) u_[idx(k)] = u_try_[idx(k)].cwiseMax(data.u_min).cwiseMin(data.u_max);
    for (int k = 1; k <= n_; ++k) x_[idx(k)] = x_try_[idx(k)];
    cost = c_try;
    l1 = l1_try;
    dmax = dmax_try;
    stats.line_search_us += us_since(t_phase);

    if (one_iteration) {
      // Real-time iteration: one iteration, then the KKT residual of the plan returned at its own
      // linearisation (the next solve re-linearises at the shifted iterate anyway: new state, new yaw).
      t_phase = Clock::now();
      linearise(data, true);
      stats.kkt_residual = kkt_residual(data);
      stats.converged = qp_ok && dmax < tolerance_ &&
                        (alpha * step_max < tolerance_ || stats.kkt_residual < kkt_tolerance);
      stats.linearise_us += us_since(t_phase);
      break;
    }
    if (qp_ok && alpha * step_max < tolerance_ && dmax < tolerance_) {
      stats.converged = true;
      break;
    }
    if (iter == max_iterations_) break;
    // Linearise at the new iterate (the next iteration's QP needs it) and test its KKT conditions:
    // after a full step of a settled QP, with the defects below tolerance, a projected Lagrangian
    // input gradient below kkt_tolerance means that the next QP step would be below tolerance (see
    // kkt_tolerance), so the iteration that would only confirm convergence is skipped.
    t_phase = Clock::now();
    linearise(data, true);
    if (qp_ok && alpha == 1.0 && dmax < tolerance_) {
      const double kkt = kkt_residual(data);
      stats.kkt_residual = kkt;
      if (kkt < kkt_tolerance) {
        stats.linearise_us += us_since(t_phase);
        stats.converged = true;
        break;
      }
    }
    stats.kkt_residual = std::numeric_limits<double>::quiet_NaN();  // stale after the next step
    stats.linearise_us += us_since(t_phase);
  }

  stats.cost = cost;
  stats.max_defect = dmax;
  bool finite = std::isfinite(cost) && std::isfinite(dmax);
  for (int k = 0; k < n_ && finite; ++k) finite = u_[idx(k)].allFinite() && x_[idx(k + 1)].allFinite();
  stats.usable = finite;
  return stats;
}

}  // namespace edgefly::mpc
