// edgefly-identify's core: fits the MPC model constants (paper Eq. 1: drag A, attitude gains K and
// time constants tau, thrust scale) to an aligned flight as a bounded Ceres least-squares problem of
// multi-step prediction residuals (prediction_residual.hpp), with residual statistics before/after
// and formal standard deviations. No DDS, no files: see recording.hpp and mpc_config.hpp for I/O.
#pragma once

#include <edgefly/common/params.hpp>
#include <edgefly/identify/alignment.hpp>
#include <edgefly/identify/prediction_residual.hpp>
#include <edgefly/mpc/params.hpp>

#include <array>
#include <string>
#include <vector>

namespace edgefly::identify {

/// Options of the identification (the tool's command line maps onto these; schema in bind()).
struct Params {
  double mass_kg = 1.5;          // [kg] thrust_n / mass_kg = the MPC's mass-normalised thrust
  AlignOptions align;
  int horizon_steps = 10;        // M: prediction window in odometry intervals (1 = one-step fit)
  int window_stride = 1;         // a window starts every this many intervals
  double sigma_velocity_mps = 0.05;  // [m/s] residual scale of the velocity channels
  double sigma_attitude_rad = 0.01;  // [rad] residual scale of roll, pitch
  std::string loss = "huber";    // none | huber | cauchy (on the scaled residual)
  double loss_scale = 3.0;       // robust loss kink, in units of sigma
  std::string fixed;             // comma-separated parameter names held at the initial value
  double delay_search_max_s = 0.0;   // > 0: try command delays 0..this and keep the best fit
  double delay_search_step_s = 0.005;
  int max_iterations = 100;
  int threads = 1;
};

/// Declares every option in `table` (default = current field value, range, help).
void bind(params::Table& table, Params& params);

/// Names of the kNp parameters as --fix and the report spell them, and their MPC config keys.
extern const std::array<const char*, kNp> kParamNames;  // drag_x ... thrust_scale
extern const std::array<const char*, kNp> kParamKeys;   // model.drag_coefficients_1ps[0] ... model.thrust_scale
/// Bounds of each parameter: the MPC schema's ranges (so the result always loads).
extern const std::array<double, kNp> kLowerBound, kUpperBound;

using ParamVec = std::array<double, kNp>;
ParamVec to_vector(const mpc::Params& p);
/// `base` with the model constants replaced by theta.
mpc::Params with_model(mpc::Params base, const ParamVec& theta);

/// RMS of the unweighted prediction error per channel (vx, vy, vz [m/s], roll, pitch [rad]); NaN
/// (rms and max_abs) when count == 0.
struct ResidualStats {
  std::array<double, kNy> rms{};
  std::array<double, kNy> max_abs{};
  long count = 0;  // prediction points per channel
};

struct FitResult {
  ParamVec initial{}, estimate{}, stddev{};  // stddev: formal 1-sigma from the Gauss-Newton covariance
  std::array<bool, kNp> fixed{}, at_bound{};
  bool covariance_ok = false;
  ResidualStats before_one_step, after_one_step;  // one-interval prediction, all valid intervals
  ResidualStats before_horizon, after_horizon;    // every point of every M-step window
  int windows = 0, valid_intervals = 0, intervals = 0;
  DropCounts dropped;
  double command_delay_s = 0.0;
  double initial_cost = 0.0, final_cost = 0.0;  // Ceres cost (1/2 sum rho(|r|^2)) per window
  int iterations = 0;
  bool usable = false;  // Ceres says the solution is usable and every estimate is finite
  std::string solver_report;  // Ceres BriefReport
};

/// Prediction error of `theta` on `flight` over windows of `steps` intervals.
ResidualStats prediction_stats(const AlignedFlight& flight, const ParamVec& theta, int steps, int stride);

/// Fits the model to an aligned flight, starting from (and holding `params.fixed` at) `initial`.
/// Throws InputError when there is no complete window or `params.fixed` names an unknown parameter.
FitResult fit(const AlignedFlight& flight, const Params& params, const ParamVec& initial);

/// Aligns and fits; with params.delay_search_max_s > 0, repeats for each command delay of the grid
/// and returns the fit of lowest cost per window.
FitResult identify(const Recording& recording, const Params& params, const ParamVec& initial);

/// The fit as a human-readable report: parameters (initial, identified, +-sigma, flags), residual
/// RMS per channel before/after, data used and dropped.
std::string format_report(const FitResult& result, int horizon_steps);

/// The fit as JSON (same content as the report) for scripts and tests.
std::string report_json(const FitResult& result, int horizon_steps);

}  // namespace edgefly::identify
