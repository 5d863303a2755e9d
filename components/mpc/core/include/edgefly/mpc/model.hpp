// The prediction model of the MPC: paper Eq. 1 with drag -diag(A) v, in the yaw frame of the
// measured heading, discretised with forward Euler (as in the paper) and its analytic Jacobians.
//
//   x = [p_W (3), v_W (3), phi, theta],  u = [T, phi_ref, theta_ref]
//   p' = v
//   v' = Rz(yaw) * s*T * [cos(phi) sin(theta), -sin(phi), cos(phi) cos(theta)] - [0, 0, g] - diag(A) v
//   phi'   = (K_phi   phi_ref   - phi)   / tau_phi
//   theta' = (K_theta theta_ref - theta) / tau_theta
//   x_{k+1} = x_k + dt f(x_k, u_k)
//
// phi, theta are the ZYX roll and pitch, i.e. attitude relative to the yaw frame; yaw is not a state
// (held at the measured yaw over the horizon, commanded separately as a yaw rate), s = thrust_scale.
#pragma once

#include <edgefly/common/types.hpp>
#include <edgefly/mpc/params.hpp>

#include <Eigen/Core>

#include <cmath>

namespace edgefly::mpc {

constexpr int kNx = 8;  // state size
constexpr int kNu = 3;  // input size

using StateVec = Eigen::Matrix<double, kNx, 1>;
using InputVec = Eigen::Matrix<double, kNu, 1>;
using StateMat = Eigen::Matrix<double, kNx, kNx>;
using InputMat = Eigen::Matrix<double, kNx, kNu>;

// State / input indices.
enum : int { kPx = 0, kPy, kPz, kVx, kVy, kVz, kRoll, kPitch };
enum : int { kThrust = 0, kRollRef, kPitchRef };

/// Model constants (from Params) plus the yaw the horizon is held at.
struct Model {
  double drag[3] = {0.01, 0.01, 0.0};  // [1/s] (the generic defaults of Params; from() sets them)
  double k_roll = 1.0, k_pitch = 1.0;
  double tau_roll_s = 0.1, tau_pitch_s = 0.1;
  double thrust_scale = 1.0;
  double gravity_mps2 = kGravity_mps2;
  double cos_yaw = 1.0, sin_yaw = 0.0;

  static Model from(const Params& p) {
    Model m;
    for (int i = 0; i < 3; ++i) m.drag[i] = p.drag_coefficients_1ps[static_cast<std::size_t>(i)];
    m.k_roll = p.roll_gain;
    m.k_pitch = p.pitch_gain;
    m.tau_roll_s = p.roll_time_constant_s;
    m.tau_pitch_s = p.pitch_time_constant_s;
    m.thrust_scale = p.thrust_scale;
    return m;
  }
  void set_yaw(double yaw_rad) {
    cos_yaw = std::cos(yaw_rad);
    sin_yaw = std::sin(yaw_rad);
  }
  /// Thrust that hovers [m/s^2].
  double hover_thrust() const { return gravity_mps2 / thrust_scale; }

  /// Continuous dynamics f(x, u); templated so that tests can compare with automatic differentiation.
  template <typename T>
  void derivative(const T* x, const T* u, T* xdot) const {
    using std::cos;
    using std::sin;
    const T cphi = cos(x[kRoll]), sphi = sin(x[kRoll]);
    const T cth = cos(x[kPitch]), sth = sin(x[kPitch]);
    const T thrust = thrust_scale * u[kThrust];
    // Thrust direction in the yaw frame, then rotated by yaw into the world frame.
    const T ax_y = thrust * cphi * sth;
    const T ay_y = -thrust * sphi;
    const T az_y = thrust * cphi * cth;
    xdot[kPx] = x[kVx];
    xdot[kPy] = x[kVy];
    xdot[kPz] = x[kVz];
    xdot[kVx] = cos_yaw * ax_y - sin_yaw * ay_y - drag[0] * x[kVx];
    xdot[kVy] = sin_yaw * ax_y + cos_yaw * ay_y - drag[1] * x[kVy];
    xdot[kVz] = az_y - gravity_mps2 - drag[2] * x[kVz];
    xdot[kRoll] = (k_roll * u[kRollRef] - x[kRoll]) / tau_roll_s;
    xdot[kPitch] = (k_pitch * u[kPitchRef] - x[kPitch]) / tau_pitch_s;
  }

  /// One forward-Euler step of length h [s].
  template <typename T>
  void step(const T* x, const T* u, double h, T* x_next) const {
    T xdot[kNx];
    derivative(x, u, xdot);
    for (int i = 0; i < kNx; ++i) x_next[i] = x[i] + h * xdot[i];
  }

  StateVec step(const StateVec& x, const InputVec& u, double h) const {
    StateVec out;
    step(x.data(), u.data(), h, out.data());
    return out;
  }

  /// Forward-Euler step and its Jacobians A = dx_next/dx, B = dx_next/du (analytic).
  void step_jacobians(const StateVec& x, const InputVec& u, double h, StateVec* x_next, StateMat* A,
                      InputMat* B) const {
    const double cphi = std::cos(x[kRoll]), sphi = std::sin(x[kRoll]);
    const double cth = std::cos(x[kPitch]), sth = std::sin(x[kPitch]);
    const double s = thrust_scale;
    const double T = s * u[kThrust];
    // Yaw-frame thrust direction and its partial derivatives.
    const double dx_y = cphi * sth, dy_y = -sphi, dz_y = cphi * cth;
    const double dphi_x = -sphi * sth, dphi_y = -cphi, dphi_z = -sphi * cth;  // d/dphi
    const double dth_x = cphi * cth, dth_z = -cphi * sth;                    // d/dtheta (y part is 0)
    if (x_next) {
      StateVec xdot;
      derivative(x.data(), u.data(), xdot.data());
      *x_next = x + h * xdot;
    }
    if (A) {
      A->setIdentity();
      for (int i = 0; i < 3; ++i) {
        (*A)(kPx + i, kVx + i) = h;
        (*A)(kVx + i, kVx + i) = 1.0 - h * drag[i];
      }
      (*A)(kVx, kRoll) = h * T * (cos_yaw * dphi_x - sin_yaw * dphi_y);
      (*A)(kVy, kRoll) = h * T * (sin_yaw * dphi_x + cos_yaw * dphi_y);
      (*A)(kVz, kRoll) = h * T * dphi_z;
      (*A)(kVx, kPitch) = h * T * cos_yaw * dth_x;
      (*A)(kVy, kPitch) = h * T * sin_yaw * dth_x;
      (*A)(kVz, kPitch) = h * T * dth_z;
      (*A)(kRoll, kRoll) = 1.0 - h / tau_roll_s;
      (*A)(kPitch, kPitch) = 1.0 - h / tau_pitch_s;
    }
    if (B) {
      B->setZero();
      (*B)(kVx, kThrust) = h * s * (cos_yaw * dx_y - sin_yaw * dy_y);
      (*B)(kVy, kThrust) = h * s * (sin_yaw * dx_y + cos_yaw * dy_y);
      (*B)(kVz, kThrust) = h * s * dz_y;
      (*B)(kRoll, kRollRef) = h * k_roll / tau_roll_s;
      (*B)(kPitch, kPitchRef) = h * k_pitch / tau_pitch_s;
    }
  }
};

// Products with the step Jacobian A that use its structure: A's only nonzeros are the diagonal,
// A(p_i, v_i) and A(v_i, phi), A(v_i, theta) (see step_jacobians). About 5x fewer flops than a dense
// 8x8x8 product in the Riccati recursion; tested against the dense products.

/// P * A for any 8-row-compatible P (n x 8).
template <int Rows>
Eigen::Matrix<double, Rows, kNx> times_A(const Eigen::Matrix<double, Rows, kNx>& P, const StateMat& A) {
  Eigen::Matrix<double, Rows, kNx> out;
  for (int i = 0; i < 3; ++i) {
    out.col(kPx + i) = A(kPx + i, kPx + i) * P.col(kPx + i);
    out.col(kVx + i) = A(kPx + i, kVx + i) * P.col(kPx + i) + A(kVx + i, kVx + i) * P.col(kVx + i);
  }
  out.col(kRoll) = A(kRoll, kRoll) * P.col(kRoll) + A(kVx, kRoll) * P.col(kVx) + A(kVy, kRoll) * P.col(kVy) +
                   A(kVz, kRoll) * P.col(kVz);
  out.col(kPitch) = A(kPitch, kPitch) * P.col(kPitch) + A(kVx, kPitch) * P.col(kVx) +
                    A(kVy, kPitch) * P.col(kVy) + A(kVz, kPitch) * P.col(kVz);
  return out;
}

/// A' * M for M (8 x Cols).
template <int Cols>
Eigen::Matrix<double, kNx, Cols> A_transpose_times(const StateMat& A, const Eigen::Matrix<double, kNx, Cols>& M) {
  Eigen::Matrix<double, kNx, Cols> out;
  for (int i = 0; i < 3; ++i) {
    out.row(kPx + i) = A(kPx + i, kPx + i) * M.row(kPx + i);
    out.row(kVx + i) = A(kPx + i, kVx + i) * M.row(kPx + i) + A(kVx + i, kVx + i) * M.row(kVx + i);
  }
  out.row(kRoll) = A(kRoll, kRoll) * M.row(kRoll) + A(kVx, kRoll) * M.row(kVx) + A(kVy, kRoll) * M.row(kVy) +
                   A(kVz, kRoll) * M.row(kVz);
  out.row(kPitch) = A(kPitch, kPitch) * M.row(kPitch) + A(kVx, kPitch) * M.row(kVx) +
                    A(kVy, kPitch) * M.row(kVy) + A(kVz, kPitch) * M.row(kVz);
  return out;
}

// Products with the input Jacobian B that use its structure (see Model::step_jacobians): the thrust
// column is nonzero only in the velocity rows, the roll / pitch reference columns only in the roll /
// pitch rows. 5 nonzeros of 24.

/// P * B for P (Rows x 8).
template <int Rows>
Eigen::Matrix<double, Rows, kNu> times_B(const Eigen::Matrix<double, Rows, kNx>& P, const InputMat& B) {
  Eigen::Matrix<double, Rows, kNu> out;
  out.col(kThrust) = B(kVx, kThrust) * P.col(kVx) + B(kVy, kThrust) * P.col(kVy) + B(kVz, kThrust) * P.col(kVz);
  out.col(kRollRef) = B(kRoll, kRollRef) * P.col(kRoll);
  out.col(kPitchRef) = B(kPitch, kPitchRef) * P.col(kPitch);
  return out;
}

/// B' * M for M (8 x Cols).
template <int Cols>
Eigen::Matrix<double, kNu, Cols> B_transpose_times(const InputMat& B, const Eigen::Matrix<double, kNx, Cols>& M) {
  Eigen::Matrix<double, kNu, Cols> out;
  out.row(kThrust) = B(kVx, kThrust) * M.row(kVx) + B(kVy, kThrust) * M.row(kVy) + B(kVz, kThrust) * M.row(kVz);
  out.row(kRollRef) = B(kRoll, kRollRef) * M.row(kRoll);
  out.row(kPitchRef) = B(kPitch, kPitchRef) * M.row(kPitch);
  return out;
}

/// B * du.
inline StateVec B_times(const InputMat& B, const InputVec& du) {
  StateVec out = StateVec::Zero();
  out.segment<3>(kVx) = B.block<3, 1>(kVx, kThrust) * du[kThrust];
  out[kRoll] = B(kRoll, kRollRef) * du[kRollRef];
  out[kPitch] = B(kPitch, kPitchRef) * du[kPitchRef];
  return out;
}

}  // namespace edgefly::mpc
