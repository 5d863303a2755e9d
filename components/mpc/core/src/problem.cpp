// Problem data setup and the solver-independent evaluation of Eq. 2, defects and optimality.
#include <edgefly/mpc/problem.hpp>

#include <algorithm>
#include <cmath>

namespace edgefly::mpc {

ProblemData::ProblemData(const Params& p)
    : horizon_steps(p.horizon_steps), dt_s(p.dt_s), model(Model::from(p)) {
  const auto n = static_cast<std::size_t>(p.horizon_steps);
  x_ref.assign(n + 1, StateVec::Zero());
  u_ref.assign(n, hover_input());
  for (int i = 0; i < 3; ++i) {
    const auto si = static_cast<std::size_t>(i);
    q_x[kPx + i] = p.weight_position[si];
    q_x[kVx + i] = p.weight_velocity[si];
    q_u[i] = p.weight_input[si];
    q_du[i] = p.weight_input_rate[si];
  }
  q_x[kRoll] = p.weight_attitude[0];
  q_x[kPitch] = p.weight_attitude[1];
  u_min << p.thrust_min_mps2, -p.max_tilt_rad, -p.max_tilt_rad;
  u_max << p.thrust_max_mps2, p.max_tilt_rad, p.max_tilt_rad;
  u_prev = hover_input();
}

InputVec ProblemData::hover_input() const { return InputVec(model.hover_thrust(), 0.0, 0.0); }

double trajectory_cost(const ProblemData& d, const std::vector<StateVec>& x, const std::vector<InputVec>& u) {
  double cost = 0.0;
  for (int k = 0; k < d.horizon_steps; ++k) {
    const auto sk = static_cast<std::size_t>(k);
    const StateVec ex = x[sk + 1] - d.x_ref[sk + 1];
    const InputVec eu = u[sk] - d.u_ref[sk];
    const InputVec du = u[sk] - (k == 0 ? d.u_prev : u[sk - 1]);
    cost += ex.dot(d.q_x.cwiseProduct(ex)) + eu.dot(d.q_u.cwiseProduct(eu)) + du.dot(d.q_du.cwiseProduct(du));
  }
  return cost;
}

double max_defect(const ProblemData& d, const std::vector<StateVec>& x, const std::vector<InputVec>& u) {
  double worst = 0.0;
  for (int k = 0; k < d.horizon_steps; ++k) {
    const auto sk = static_cast<std::size_t>(k);
    const StateVec xk = k == 0 ? d.x0 : x[sk];
    const StateVec def = d.model.step(xk, u[sk], d.dt_s) - x[sk + 1];
    worst = std::max(worst, def.cwiseAbs().maxCoeff());
  }
  return worst;
}

double projected_gradient_norm(const ProblemData& d, const std::vector<InputVec>& u) {
  const int n = d.horizon_steps;
  const auto sn = static_cast<std::size_t>(n);
  std::vector<StateVec> x(sn + 1);
  std::vector<StateMat> A(sn);
  std::vector<InputMat> B(sn);
  x[0] = d.x0;
  for (std::size_t k = 0; k < sn; ++k) d.model.step_jacobians(x[k], u[k], d.dt_s, &x[k + 1], &A[k], &B[k]);
  // Adjoint of the rolled-out cost: lambda_k = dJ/dx_k (through the future).
  StateVec lam = 2.0 * d.q_x.cwiseProduct(x[sn] - d.x_ref[sn]);
  double worst = 0.0;
  for (int k = n - 1; k >= 0; --k) {
    const auto sk = static_cast<std::size_t>(k);
    const InputVec prev = k == 0 ? d.u_prev : u[sk - 1];
    InputVec g = 2.0 * d.q_u.cwiseProduct(u[sk] - d.u_ref[sk]) + 2.0 * d.q_du.cwiseProduct(u[sk] - prev);
    if (k + 1 < n) g -= 2.0 * d.q_du.cwiseProduct(u[sk + 1] - u[sk]);
    g += B[sk].transpose() * lam;
    for (int i = 0; i < kNu; ++i) {
      double gi = g[i];
      const double span = d.u_max[i] - d.u_min[i];
      if (u[sk][i] <= d.u_min[i] + 1e-9 * span) gi = std::min(gi, 0.0);  // may only move up
      if (u[sk][i] >= d.u_max[i] - 1e-9 * span) gi = std::max(gi, 0.0);  // may only move down
      worst = std::max(worst, std::abs(gi));
    }
    if (k >= 1) lam = 2.0 * d.q_x.cwiseProduct(x[sk] - d.x_ref[sk]) + A[sk].transpose() * lam;
  }
  return worst;
}

}  // namespace edgefly::mpc
