// Configuration of the MPC core: horizon, model (paper Eq. 1), weights (Eq. 2), bounds, yaw handling,
// delay compensation and solver options. Declared once in bind(); defaults are the field values below.
#pragma once

#include <edgefly/common/params.hpp>
#include <edgefly/common/types.hpp>

#include <string>
#include <vector>

namespace edgefly::mpc {

/// MpcCommand.plan is a bounded sequence<PlanInput, 400>: a longer horizon could not be published.
constexpr int kMaxHorizonSteps = 400;

struct Params {
  // ---- horizon
  int horizon_steps = 100;  // N: the paper runs N = 100 at 100 Hz
  double dt_s = 0.01;       // [s] step of the forward-Euler discretisation and of the plan

  // ---- backend
  std::string solver = "riccati";  // "riccati" | "ceres"

  // ---- model (Eq. 1, drag acting as -diag(A) v)
  // Generic defaults, not any vehicle's: an almost drag-free multirotor with an ideal first-order
  // attitude loop. The shipped vehicle's identified model (the simulated Firefly: A = 0.187 1/s in x
  // and y, 18x this default) is in bringup/uav1/mpc.yaml, the config every launch file, the compose
  // file and the image use; identify another vehicle with edgefly-identify (docs/identify.md).
  std::vector<double> drag_coefficients_1ps{0.01, 0.01, 0.0};
  double roll_gain = 1.0;             // K_phi: steady-state roll / roll reference
  double pitch_gain = 1.0;            // K_theta
  double roll_time_constant_s = 0.1;  // tau_phi [s] of the closed attitude loop
  double pitch_time_constant_s = 0.1; // tau_theta [s]
  double thrust_scale = 1.0;          // actual acceleration / commanded mass-normalised thrust

  // ---- weights of Eq. 2 (diagonals; tuned for a 1 m step < 10% overshoot and the 2 m circle)
  std::vector<double> weight_position{40.0, 40.0, 60.0};
  std::vector<double> weight_velocity{10.0, 10.0, 15.0};
  std::vector<double> weight_attitude{1.0, 1.0};
  std::vector<double> weight_input{0.1, 5.0, 5.0};       // [T, phi_ref, theta_ref] vs hover
  std::vector<double> weight_input_rate{0.1, 10.0, 10.0};  // smoothness of consecutive inputs

  // ---- input bounds
  double thrust_min_mps2 = 2.0;
  double thrust_max_mps2 = 20.0;
  double max_tilt_rad = 0.6;  // beyond this the small-tilt attitude loop of the simulator saturates

  // ---- references
  bool feedforward = false;  // attitude and input references from the reference acceleration
  double reference_preview_s = 1.5;  // [s] the preview the reference generator sends

  // ---- yaw (not in the model: held at the measured yaw over the horizon)
  double yaw_gain_1ps = 1.5;           // k_yaw of yaw_rate = k_yaw * wrap(yaw_ref - yaw) + yaw_rate_ref
  double max_yaw_rate_rad_s = 1.0;

  // ---- delay compensation
  bool delay_compensation = true;  // predict the state forward by the loop delay before solving
  double max_delay_s = 0.3;        // larger measured delays are clamped (and the plan is still sent)
  bool applied_feedback = true;    // predict with what the relay reports it flew (RelayStatus.applied*)
  double feedback_max_age_s = 0.25;  // [s] older feedback (robot clock) is not used: the sent plans are

  // ---- solver options
  // riccati: "sqp" iterates to `tolerance` (at most max_iterations SQP iterations per sample);
  // "rti" (real-time iteration) takes exactly one SQP iteration per sample from the shifted warm
  // start and reports the KKT residual of the plan it returns (docs/mpc.md, "Real-time iteration").
  // sqp stays the default until rti has been flown in the closed-loop tests (so far: benchmark only).
  std::string scheme = "sqp";
  int max_iterations = 10;   // riccati sqp: SQP iterations; ceres: LM iterations per Solve
  double tolerance = 1e-5;   // riccati: max |step| and max |defect| for convergence
  int qp_max_iterations = 20;  // riccati: active-set (PDAS) iterations per QP
  int ceres_outer_iterations = 4;    // augmented-Lagrangian multiplier updates (one Solve each)
  // mu of the augmented Lagrangian. Defects are per 10 ms step, i.e. tiny next to the costates:
  // 1e8 closes them to ~1e-8 within 1-2 outer iterations; 1e4 leaves 1e-3 after 10.
  double ceres_penalty = 1e8;
  double ceres_defect_tolerance = 1e-6;  // stop the outer loop when max |defect| is below this
  // LM stops when max |projected gradient| of the augmented-Lagrangian objective is below this
  // (saves the confirming linear solve in steady tracking; 1e-12 = end on the function tolerance).
  double ceres_gradient_tolerance = 1e-6;
};

/// Declares every key of Params in `table` (default = current field value, range, help).
void bind(params::Table& table, Params& params);

/// Validates `params` with the same schema; returns every error ("key: value ... (fix)"), empty if valid.
std::vector<std::string> validate(const Params& params);

/// Throws params::ConfigError listing every problem when `params` is invalid.
void validate_or_throw(const Params& params);

}  // namespace edgefly::mpc
