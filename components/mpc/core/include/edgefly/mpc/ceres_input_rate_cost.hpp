// Ceres residual: the smoothness term of Eq. 2 between consecutive inputs.
//
//   r = sqrt(Qdu) (u_k - u_{k-1})        (3 residuals; parameters u_k, u_{k-1})
//   dr/du_k = diag(sqrt(Qdu)),  dr/du_{k-1} = -diag(sqrt(Qdu))
//
// For k = 0, u_{-1} is a constant parameter block holding the input last sent.
#pragma once

#include <edgefly/mpc/model.hpp>

#include <ceres/sized_cost_function.h>

namespace edgefly::mpc {

class InputRateCost final : public ceres::SizedCostFunction<kNu, kNu, kNu> {
 public:
  explicit InputRateCost(const InputVec* sqrt_q) : sqrt_q_(sqrt_q) {}

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const Eigen::Map<const InputVec> u(parameters[0]);
    const Eigen::Map<const InputVec> u_prev(parameters[1]);
    Eigen::Map<InputVec> r(residuals);
    r = sqrt_q_->cwiseProduct(u - u_prev);
    using Jac = Eigen::Map<Eigen::Matrix<double, kNu, kNu, Eigen::RowMajor>>;
    if (jacobians && jacobians[0]) Jac{jacobians[0]} = sqrt_q_->asDiagonal();
    if (jacobians && jacobians[1]) Jac{jacobians[1]} = -Eigen::Matrix<double, kNu, kNu>(sqrt_q_->asDiagonal());
    return true;
  }

 private:
  const InputVec* sqrt_q_;
};

}  // namespace edgefly::mpc
