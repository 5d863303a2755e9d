// The optimal control problem both backends solve (paper Eq. 2 subject to Eq. 1 and input bounds):
//
//   min  sum_{k=1..N}   (x_k - xd_k)' Qx (x_k - xd_k)
//      + sum_{k=0..N-1} (u_k - ud_k)' Qu (u_k - ud_k) + (u_k - u_{k-1})' Qdu (u_k - u_{k-1})
//   s.t. x_{k+1} = F(x_k, u_k) (forward Euler of Eq. 1), x_0 given, u_{-1} = the input last sent,
//        u_min <= u_k <= u_max.
//
// u_k is plan step k (it applies over [t0 + k dt, t0 + (k+1) dt)); x_k is the state at t0 + k dt.
// The paper's index j = 1..N pairs x_j with u_j; here u_j of the paper is u_{j-1}.
#pragma once

#include <edgefly/mpc/model.hpp>
#include <edgefly/mpc/params.hpp>

#include <vector>

namespace edgefly::mpc {

struct ProblemData {
  int horizon_steps = 0;  // N
  double dt_s = 0.01;
  Model model;  // including the yaw the horizon is held at
  StateVec x0 = StateVec::Zero();
  InputVec u_prev = InputVec::Zero();  // u_{-1}
  std::vector<StateVec> x_ref;         // N+1 entries; x_ref[k] is xd for x_k (k = 0 unused)
  std::vector<InputVec> u_ref;         // N entries; u_ref[k] is ud for u_k
  StateVec q_x = StateVec::Zero();     // diagonals of Qx, Qu, Qdu
  InputVec q_u = InputVec::Zero();
  InputVec q_du = InputVec::Zero();
  InputVec u_min = InputVec::Zero();
  InputVec u_max = InputVec::Zero();

  /// Sizes the arrays for params.horizon_steps and fills weights, bounds, model; references = hover at 0.
  explicit ProblemData(const Params& params);
  ProblemData() = default;

  /// Hover input u = [g/s, 0, 0].
  InputVec hover_input() const;
};

/// Eq. 2 cost of a trajectory (states x[0..N], inputs u[0..N-1]).
double trajectory_cost(const ProblemData& data, const std::vector<StateVec>& x, const std::vector<InputVec>& u);

/// Largest |F(x_k, u_k) - x_{k+1}| over the horizon (x[0] is replaced by data.x0).
double max_defect(const ProblemData& data, const std::vector<StateVec>& x, const std::vector<InputVec>& u);

/// First-order optimality of the inputs u for the single-shooting problem (states rolled out from
/// x0): the largest |projected gradient| of the cost w.r.t. u_k, where at a bound only the component
/// pointing out of the box counts. Zero (to rounding) at a KKT point of the box-constrained problem.
double projected_gradient_norm(const ProblemData& data, const std::vector<InputVec>& u);

}  // namespace edgefly::mpc
