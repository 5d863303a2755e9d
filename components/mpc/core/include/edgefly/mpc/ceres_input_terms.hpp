// Ceres residual: the input term (deviation from the hover / feed-forward input) and the input-rate
// (smoothness) term of Eq. 2 for one u_k, stacked in one residual block: 3 residual blocks per stage
// instead of 4 cut Ceres' per-block evaluation work (measured ~3% per solve at N = 100, docs/mpc.md).
//
//   r = [ sqrt(Qu)  (u_k - ud_k)    ]     (6 residuals; parameters u_k, u_{k-1})
//       [ sqrt(Qdu) (u_k - u_{k-1}) ]
//   dr/du_k = [diag(sqrt(Qu)); diag(sqrt(Qdu))],  dr/du_{k-1} = [0; -diag(sqrt(Qdu))]
//
// For k = 0, u_{-1} is a constant parameter block holding the input last sent.
#pragma once

#include <edgefly/mpc/model.hpp>

#include <ceres/sized_cost_function.h>

namespace edgefly::mpc {

class InputTerms final : public ceres::SizedCostFunction<2 * kNu, kNu, kNu> {
 public:
  InputTerms(const InputVec* u_ref, const InputVec* sqrt_qu, const InputVec* sqrt_qdu)
      : u_ref_(u_ref), sqrt_qu_(sqrt_qu), sqrt_qdu_(sqrt_qdu) {}

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const Eigen::Map<const InputVec> u(parameters[0]);
    const Eigen::Map<const InputVec> u_prev(parameters[1]);
    Eigen::Map<Eigen::Matrix<double, 2 * kNu, 1>> r(residuals);
    r.head<kNu>() = sqrt_qu_->cwiseProduct(u - *u_ref_);
    r.tail<kNu>() = sqrt_qdu_->cwiseProduct(u - u_prev);
    if (jacobians == nullptr) return true;
    using Jac = Eigen::Map<Eigen::Matrix<double, 2 * kNu, kNu, Eigen::RowMajor>>;
    if (jacobians[0]) {
      Jac J{jacobians[0]};
      J.topRows<kNu>() = sqrt_qu_->asDiagonal();
      J.bottomRows<kNu>() = sqrt_qdu_->asDiagonal();
    }
    if (jacobians[1]) {
      Jac J{jacobians[1]};
      J.topRows<kNu>().setZero();
      J.bottomRows<kNu>() = -Eigen::Matrix<double, kNu, kNu>(sqrt_qdu_->asDiagonal());
    }
    return true;
  }

 private:
  const InputVec* u_ref_;
  const InputVec* sqrt_qu_;
  const InputVec* sqrt_qdu_;
};

}  // namespace edgefly::mpc
