// Ceres residual: the dynamics defect of one shooting interval, as an augmented-Lagrangian term.
//
//   c = F(x_k, u_k) - x_{k+1}            (forward Euler of Eq. 1, model.hpp)
//   r = sqrt(mu) (c + lambda_k / mu)     (8 residuals; 1/2 |r|^2 = lambda' c + mu/2 |c|^2 + const)
//   dr/dx_k = sqrt(mu) A,  dr/du_k = sqrt(mu) B,  dr/dx_{k+1} = -sqrt(mu) I
//
// mu, lambda_k and the model (with the yaw of this solve) are read through pointers; the outer
// loop updates lambda_k += mu c between Solve calls.
#pragma once

#include <edgefly/mpc/model.hpp>

#include <ceres/sized_cost_function.h>

#include <cmath>

namespace edgefly::mpc {

class DynamicsDefect final : public ceres::SizedCostFunction<kNx, kNx, kNu, kNx> {
 public:
  DynamicsDefect(const Model* model, double dt_s, const double* mu, const StateVec* lambda)
      : model_(model), dt_s_(dt_s), mu_(mu), lambda_(lambda) {}

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const Eigen::Map<const StateVec> x(parameters[0]);
    const Eigen::Map<const InputVec> u(parameters[1]);
    const Eigen::Map<const StateVec> x_next(parameters[2]);
    const double s = std::sqrt(*mu_);
    StateVec f;
    StateMat A;
    InputMat B;
    const bool need_jac = jacobians && (jacobians[0] || jacobians[1]);
    model_->step_jacobians(x, u, dt_s_, &f, need_jac ? &A : nullptr, need_jac ? &B : nullptr);
    Eigen::Map<StateVec> r(residuals);
    r = s * (f - x_next + *lambda_ / *mu_);
    if (jacobians) {
      using JacX = Eigen::Map<Eigen::Matrix<double, kNx, kNx, Eigen::RowMajor>>;
      using JacU = Eigen::Map<Eigen::Matrix<double, kNx, kNu, Eigen::RowMajor>>;
      if (jacobians[0]) JacX{jacobians[0]} = s * A;
      if (jacobians[1]) JacU{jacobians[1]} = s * B;
      if (jacobians[2]) JacX{jacobians[2]} = -s * StateMat::Identity();
    }
    return true;
  }

 private:
  const Model* model_;
  double dt_s_;
  const double* mu_;
  const StateVec* lambda_;
};

}  // namespace edgefly::mpc
