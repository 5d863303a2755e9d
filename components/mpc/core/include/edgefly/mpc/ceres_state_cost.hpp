// Ceres residual: the state term of Eq. 2 for one x_k.
//
//   r = sqrt(Qx) (x_k - xd_k)            (8 residuals; 1/2 |r|^2 = 1/2 (x_k - xd_k)' Qx (x_k - xd_k))
//   dr/dx_k = diag(sqrt(Qx))
//
// xd_k and sqrt(Qx) are read through pointers so the Problem is built once and reused every step.
#pragma once

#include <edgefly/mpc/model.hpp>

#include <ceres/sized_cost_function.h>

namespace edgefly::mpc {

class StateCost final : public ceres::SizedCostFunction<kNx, kNx> {
 public:
  StateCost(const StateVec* x_ref, const StateVec* sqrt_q) : x_ref_(x_ref), sqrt_q_(sqrt_q) {}

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const Eigen::Map<const StateVec> x(parameters[0]);
    Eigen::Map<StateVec> r(residuals);
    r = sqrt_q_->cwiseProduct(x - *x_ref_);
    if (jacobians && jacobians[0]) {
      Eigen::Map<Eigen::Matrix<double, kNx, kNx, Eigen::RowMajor>> J(jacobians[0]);
      J = sqrt_q_->asDiagonal();
    }
    return true;
  }

 private:
  const StateVec* x_ref_;
  const StateVec* sqrt_q_;
};

}  // namespace edgefly::mpc
