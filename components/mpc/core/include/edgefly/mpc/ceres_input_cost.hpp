// Ceres residual: the input term of Eq. 2 for one u_k (deviation from the hover / feed-forward input).
//
//   r = sqrt(Qu) (u_k - ud_k)            (3 residuals)
//   dr/du_k = diag(sqrt(Qu))
#pragma once

#include <edgefly/mpc/model.hpp>

#include <ceres/sized_cost_function.h>

namespace edgefly::mpc {

class InputCost final : public ceres::SizedCostFunction<kNu, kNu> {
 public:
  InputCost(const InputVec* u_ref, const InputVec* sqrt_q) : u_ref_(u_ref), sqrt_q_(sqrt_q) {}

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const Eigen::Map<const InputVec> u(parameters[0]);
    Eigen::Map<InputVec> r(residuals);
    r = sqrt_q_->cwiseProduct(u - *u_ref_);
    if (jacobians && jacobians[0]) {
      Eigen::Map<Eigen::Matrix<double, kNu, kNu, Eigen::RowMajor>> J(jacobians[0]);
      J = sqrt_q_->asDiagonal();
    }
    return true;
  }

 private:
  const InputVec* u_ref_;
  const InputVec* sqrt_q_;
};

}  // namespace edgefly::mpc
