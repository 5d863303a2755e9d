// The Ceres residual of the identification: multi-step prediction error of Eq. 1 (the MPC's model)
// over a window of M odometry intervals, started from the measured state.
//
//   theta = [A_x, A_y, A_z, K_phi, K_theta, tau_phi, tau_theta, s]
//   x = [v_W, phi, theta] starts at the measurement y_k0; every substep h with averaged input u:
//     v'     = Rz(yaw_k) s T [cos(phi) sin(theta), -sin(phi), cos(phi) cos(theta)] - [0, 0, g] - diag(A) v
//     phi'   = (K_phi phi_ref - phi) / tau_phi,   theta' = (K_theta theta_ref - theta) / tau_theta
//     x <- x + h x'                                  (forward Euler, as the MPC integrates)
//   r_j = W (x(t_k0+j+1) - y_k0+j+1),  j = 0..M-1,  W = diag(1/sigma_v (3), 1/sigma_att (2))
//
// Position is not predicted: Eq. 1's p' = v adds nothing the velocity residual does not hold, and
// position error would weight the start of a window's velocity error M times.
// M = 1 is the one-step (equation-error) fit; M > 1 (output error over the window) is less biased
// by measurement noise in the start state, and is what the MPC's horizon needs to be right.
#pragma once

#include <edgefly/common/types.hpp>
#include <edgefly/identify/alignment.hpp>

#include <cmath>

namespace edgefly::identify {

/// Size of the parameter block and the index of each parameter in it.
constexpr int kNp = 8;
enum : int { kDragX = 0, kDragY, kDragZ, kRollGain, kPitchGain, kRollTau, kPitchTau, kThrustScale };

struct PredictionResidual {
  const AlignedFlight* flight = nullptr;
  int k0 = 0;      // first odometry sample of the window
  int steps = 1;   // M intervals
  double weight_velocity = 1.0;  // 1/sigma_v [s/m]
  double weight_attitude = 1.0;  // 1/sigma_att [1/rad]

  /// Simulates the window with parameters theta; writes kNy * steps residuals.
  template <typename T>
  bool operator()(const T* theta, T* residual) const {
    using std::cos;
    using std::sin;
    const OutputVec& y0 = flight->y[static_cast<std::size_t>(k0)];
    T v[3] = {T(y0[kYVx]), T(y0[kYVy]), T(y0[kYVz])};
    T phi = T(y0[kYRoll]), th = T(y0[kYPitch]);
    for (int j = 0; j < steps; ++j) {
      const Interval& iv = flight->intervals[static_cast<std::size_t>(k0 + j)];
      for (int s = 0; s < iv.substeps; ++s) {
        const Substep& u = flight->substeps[static_cast<std::size_t>(iv.first_substep + s)];
        const T thrust = theta[kThrustScale] * u.thrust_mps2;
        const T cphi = cos(phi), sphi = sin(phi), cth = cos(th), sth = sin(th);
        const T ax_y = thrust * cphi * sth, ay_y = -thrust * sphi, az_y = thrust * cphi * cth;
        const T vdot[3] = {iv.cos_yaw * ax_y - iv.sin_yaw * ay_y - theta[kDragX] * v[0],
                           iv.sin_yaw * ax_y + iv.cos_yaw * ay_y - theta[kDragY] * v[1],
                           az_y - kGravity_mps2 - theta[kDragZ] * v[2]};
        const T phidot = (theta[kRollGain] * u.roll_ref_rad - phi) / theta[kRollTau];
        const T thdot = (theta[kPitchGain] * u.pitch_ref_rad - th) / theta[kPitchTau];
        for (int i = 0; i < 3; ++i) v[i] += u.h_s * vdot[i];
        phi += u.h_s * phidot;
        th += u.h_s * thdot;
      }
      const OutputVec& y = flight->y[static_cast<std::size_t>(k0 + j + 1)];
      T* r = residual + kNy * j;
      for (int i = 0; i < 3; ++i) r[kYVx + i] = weight_velocity * (v[i] - y[kYVx + i]);
      r[kYRoll] = weight_attitude * (phi - y[kYRoll]);
      r[kYPitch] = weight_attitude * (th - y[kYPitch]);
    }
    return true;
  }
};

}  // namespace edgefly::identify
