// The Ceres fit of the MPC model to an aligned flight, its statistics and reports (see identify.hpp).
#include <edgefly/identify/identify.hpp>

#include <ceres/ceres.h>
#include <ceres/covariance.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <sstream>

namespace edgefly::identify {

const std::array<const char*, kNp> kParamNames{"drag_x",         "drag_y",          "drag_z",
                                               "roll_gain",      "pitch_gain",      "roll_time_constant_s",
                                               "pitch_time_constant_s", "thrust_scale"};
const std::array<const char*, kNp> kParamKeys{
    "model.drag_coefficients_1ps[0]", "model.drag_coefficients_1ps[1]", "model.drag_coefficients_1ps[2]",
    "model.roll_gain",                "model.pitch_gain",               "model.roll_time_constant_s",
    "model.pitch_time_constant_s",    "model.thrust_scale"};
// The MPC schema's ranges (components/mpc/core/src/params.cpp), so that every estimate loads.
const std::array<double, kNp> kLowerBound{0.0, 0.0, 0.0, 0.2, 0.2, 0.01, 0.01, 0.2};
const std::array<double, kNp> kUpperBound{5.0, 5.0, 5.0, 5.0, 5.0, 2.0, 2.0, 5.0};

void bind(params::Table& t, Params& p) {
  using params::Table;
  t.add("mass_kg", &p.mass_kg, "[kg] vehicle mass: thrust_n / mass_kg is the MPC's mass-normalised thrust", 1e-3,
        1e4);
  t.add("align.integration_step_s", &p.align.integration_step_s,
        "[s] forward-Euler substep of the prediction (the MPC's dt_s identifies the model the MPC integrates)", 1e-4,
        0.1);
  t.add("align.command_delay_s", &p.align.command_delay_s, "[s] a command stamped t acts from t + delay", 0.0, 1.0);
  t.add("align.min_altitude_m", &p.align.min_altitude_m, "[m] drop samples below this z (ground contact)",
        -Table::kInf, Table::kInf);
  t.add("align.min_thrust_mps2", &p.align.min_thrust_mps2, "[m/s^2] drop intervals with less commanded thrust",
        0.0, Table::kInf);
  t.add("align.max_gap_s", &p.align.max_gap_s, "[s] drop odometry intervals longer than this", 1e-3, 10.0);
  t.add("align.start_s", &p.align.start_s, "[s] use data from this t_s on", 0.0, Table::kInf);
  t.add("align.end_s", &p.align.end_s, "[s] use data up to this t_s (0 = to the end)", 0.0, Table::kInf);
  t.add("horizon_steps", &p.horizon_steps, "M: prediction window in odometry intervals (1 = one-step fit)", 1,
        1000);
  t.add("window_stride", &p.window_stride, "a prediction window starts every this many intervals", 1, 1000);
  t.add("sigma_velocity_mps", &p.sigma_velocity_mps, "[m/s] residual scale of vx, vy, vz", 1e-6, 100.0);
  t.add("sigma_attitude_rad", &p.sigma_attitude_rad, "[rad] residual scale of roll, pitch", 1e-6, 10.0);
  t.add("loss", &p.loss, "robust loss on each window's scaled residual", {"none", "huber", "cauchy"});
  t.add("loss_scale", &p.loss_scale, "robust loss kink: window RMS in units of sigma", 1e-3, 1e3);
  t.add("fixed", &p.fixed,
        "comma-separated parameters held at the initial value: drag_x drag_y drag_z (or drag) roll_gain pitch_gain "
        "roll_time_constant_s pitch_time_constant_s thrust_scale");
  t.add("delay_search.max_s", &p.delay_search_max_s, "[s] > 0: fit command delays 0..max and keep the best", 0.0,
        1.0);
  t.add("delay_search.step_s", &p.delay_search_step_s, "[s] grid step of the delay search", 1e-4, 1.0);
  t.add("max_iterations", &p.max_iterations, "Levenberg-Marquardt iterations", 1, 10000);
  t.add("threads", &p.threads, "Ceres threads (the machine is shared: keep it small)", 1, 64);
  t.rule([&p]() -> std::optional<std::string> {
    if (p.align.end_s == 0.0 || p.align.end_s > p.align.start_s) return std::nullopt;
    return "align.end_s: " + std::to_string(p.align.end_s) + " is not after align.start_s " +
           std::to_string(p.align.start_s) + " (raise end_s, or 0 for the whole recording)";
  });
}

ParamVec to_vector(const mpc::Params& p) {
  ParamVec v{};
  for (int i = 0; i < 3; ++i) v[static_cast<std::size_t>(kDragX + i)] = p.drag_coefficients_1ps.at(static_cast<std::size_t>(i));
  v[kRollGain] = p.roll_gain;
  v[kPitchGain] = p.pitch_gain;
  v[kRollTau] = p.roll_time_constant_s;
  v[kPitchTau] = p.pitch_time_constant_s;
  v[kThrustScale] = p.thrust_scale;
  return v;
}

mpc::Params with_model(mpc::Params p, const ParamVec& v) {
  p.drag_coefficients_1ps = {v[kDragX], v[kDragY], v[kDragZ]};
  p.roll_gain = v[kRollGain];
  p.pitch_gain = v[kPitchGain];
  p.roll_time_constant_s = v[kRollTau];
  p.pitch_time_constant_s = v[kPitchTau];
  p.thrust_scale = v[kThrustScale];
  return p;
}

namespace {

/// Start samples of the windows of `steps` valid intervals, every `stride` intervals.
std::vector<int> window_starts(const AlignedFlight& f, int steps, int stride) {
  std::vector<int> starts;
  const int n = static_cast<int>(f.intervals.size());
  int run = 0;  // valid intervals ending at k
  std::vector<int> run_end(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) {
    run = f.intervals[static_cast<std::size_t>(k)].valid ? run + 1 : 0;
    run_end[static_cast<std::size_t>(k)] = run;
  }
  for (int k0 = 0; k0 + steps <= n;) {
    if (run_end[static_cast<std::size_t>(k0 + steps - 1)] >= steps) {
      starts.push_back(k0);
      k0 += stride;
    } else {
      ++k0;  // slide to the next possible start (keeps windows aligned to the data, not a fixed grid)
    }
  }
  return starts;
}

std::vector<std::string> split_names(const std::string& s) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : s + ",") {
    if (c == ',' || c == ' ') {
      if (!cur.empty()) out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  return out;
}

std::array<bool, kNp> parse_fixed(const std::string& s) {
  std::array<bool, kNp> fixed{};
  for (const auto& name : split_names(s)) {
    if (name == "drag") {
      fixed[kDragX] = fixed[kDragY] = fixed[kDragZ] = true;
      continue;
    }
    const auto it = std::find_if(kParamNames.begin(), kParamNames.end(), [&](const char* n) { return name == n; });
    if (it == kParamNames.end()) {
      std::string valid = "drag";
      for (const char* n : kParamNames) valid += std::string(" ") + n;
      throw InputError("fixed: unknown parameter '" + name + "' (valid: " + valid + ")");
    }
    fixed[static_cast<std::size_t>(it - kParamNames.begin())] = true;
  }
  return fixed;
}

std::string drop_text(const DropCounts& d) {
  std::ostringstream s;
  s << d.outside_window << " outside the time window, " << d.low_altitude << " below min altitude, "
    << d.low_thrust << " low thrust, " << d.no_command << " before the first command, " << d.gap << " gaps, "
    << d.non_finite << " non-finite";
  return s.str();
}

}  // namespace

ResidualStats prediction_stats(const AlignedFlight& flight, const ParamVec& theta, int steps, int stride) {
  ResidualStats st;
  std::array<double, kNy> sum_sq{};
  std::vector<double> r(static_cast<std::size_t>(kNy * steps));
  for (int k0 : window_starts(flight, steps, stride)) {
    const PredictionResidual res{&flight, k0, steps, 1.0, 1.0};
    res(theta.data(), r.data());
    for (int j = 0; j < steps; ++j)
      for (int c = 0; c < kNy; ++c) {
        const double e = r[static_cast<std::size_t>(kNy * j + c)];
        sum_sq[static_cast<std::size_t>(c)] += e * e;
        st.max_abs[static_cast<std::size_t>(c)] = std::max(st.max_abs[static_cast<std::size_t>(c)], std::abs(e));
      }
    st.count += steps;
  }
  // No prediction point: no error figure (NaN, written as null beside "samples": 0), never 0.
  for (int c = 0; c < kNy; ++c) {
    const auto u = static_cast<std::size_t>(c);
    st.rms[u] = st.count ? std::sqrt(sum_sq[u] / static_cast<double>(st.count)) : std::nan("");
    if (!st.count) st.max_abs[u] = std::nan("");
  }
  return st;
}

FitResult fit(const AlignedFlight& flight, const Params& params, const ParamVec& initial) {
  FitResult out;
  out.fixed = parse_fixed(params.fixed);
  out.initial = initial;
  out.intervals = static_cast<int>(flight.intervals.size());
  out.valid_intervals = flight.valid_intervals;
  out.dropped = flight.dropped;
  out.command_delay_s = params.align.command_delay_s;
  const int M = params.horizon_steps;
  const std::vector<int> starts = window_starts(flight, M, params.window_stride);
  out.windows = static_cast<int>(starts.size());
  if (starts.empty())
    throw InputError("no window of " + std::to_string(M) + " consecutive valid odometry intervals: " +
                     std::to_string(flight.valid_intervals) + " of " + std::to_string(flight.intervals.size()) +
                     " intervals valid (dropped: " + drop_text(flight.dropped) +
                     "); lower --horizon-steps or --min-altitude-m, or record a longer flight");

  ParamVec theta = initial;
  for (int i = 0; i < kNp; ++i) {
    const auto u = static_cast<std::size_t>(i);
    if (!std::isfinite(theta[u])) throw InputError(std::string(kParamKeys[u]) + ": initial value is not finite");
    theta[u] = std::clamp(theta[u], kLowerBound[u], kUpperBound[u]);
  }

  ceres::Problem problem;
  // A window of normal residuals has |r|^2 ~ kNy*M (unit sigma each); the kink is loss_scale sigma RMS.
  const double kink = params.loss_scale * std::sqrt(static_cast<double>(kNy * M));
  for (int k0 : starts) {
    auto* cost = new ceres::AutoDiffCostFunction<PredictionResidual, ceres::DYNAMIC, kNp>(
        new PredictionResidual{&flight, k0, M, 1.0 / params.sigma_velocity_mps, 1.0 / params.sigma_attitude_rad},
        kNy * M);
    ceres::LossFunction* loss = nullptr;
    if (params.loss == "huber") loss = new ceres::HuberLoss(kink);
    else if (params.loss == "cauchy") loss = new ceres::CauchyLoss(kink);
    problem.AddResidualBlock(cost, loss, theta.data());
  }
  for (int i = 0; i < kNp; ++i) {
    problem.SetParameterLowerBound(theta.data(), i, kLowerBound[static_cast<std::size_t>(i)]);
    problem.SetParameterUpperBound(theta.data(), i, kUpperBound[static_cast<std::size_t>(i)]);
  }
  std::vector<int> fixed_idx;
  for (int i = 0; i < kNp; ++i)
    if (out.fixed[static_cast<std::size_t>(i)]) fixed_idx.push_back(i);
  if (static_cast<int>(fixed_idx.size()) == kNp) problem.SetParameterBlockConstant(theta.data());
  else if (!fixed_idx.empty()) problem.SetManifold(theta.data(), new ceres::SubsetManifold(kNp, fixed_idx));

  ceres::Solver::Options opt;
  opt.linear_solver_type = ceres::DENSE_QR;  // 8 unknowns: dense is exact and cheap
  opt.max_num_iterations = params.max_iterations;
  opt.num_threads = params.threads;
  opt.function_tolerance = 1e-12;
  opt.parameter_tolerance = 1e-12;
  opt.gradient_tolerance = 1e-14;
  ceres::Solver::Summary summary;
  ceres::Solve(opt, &problem, &summary);
  out.solver_report = summary.BriefReport();
  out.iterations = static_cast<int>(summary.iterations.size());
  out.initial_cost = summary.initial_cost / out.windows;
  out.final_cost = summary.final_cost / out.windows;
  out.estimate = theta;
  out.usable = summary.IsSolutionUsable() &&
               std::all_of(theta.begin(), theta.end(), [](double v) { return std::isfinite(v); });
  for (int i = 0; i < kNp; ++i) {
    const auto u = static_cast<std::size_t>(i);
    const double tol = 1e-6 * (1.0 + std::abs(theta[u]));
    out.at_bound[u] = !out.fixed[u] && (theta[u] - kLowerBound[u] < tol || kUpperBound[u] - theta[u] < tol);
  }

  // Formal standard deviations: (J'J)^-1 of the scaled residuals times the residual variance per
  // degree of freedom. Overlapping windows are correlated, so these are optimistic (a lower bound).
  out.stddev.fill(0.0);
  if (out.usable && static_cast<int>(fixed_idx.size()) < kNp) {
    ceres::Covariance::Options copt;
    copt.algorithm_type = ceres::DENSE_SVD;  // tolerates unexcited (rank-deficient) directions
    copt.null_space_rank = -1;
    copt.num_threads = params.threads;
    ceres::Covariance cov(copt);
    std::vector<std::pair<const double*, const double*>> blocks{{theta.data(), theta.data()}};
    if (cov.Compute(blocks, &problem)) {
      double c[kNp * kNp];
      cov.GetCovarianceBlock(theta.data(), theta.data(), c);
      const long n_res = static_cast<long>(out.windows) * kNy * M;
      const long dof = std::max<long>(1, n_res - (kNp - static_cast<long>(fixed_idx.size())));
      const double s2 = 2.0 * summary.final_cost / static_cast<double>(dof);
      for (int i = 0; i < kNp; ++i) out.stddev[static_cast<std::size_t>(i)] = std::sqrt(std::max(0.0, c[i * kNp + i] * s2));
      out.covariance_ok = true;
    }
  }

  out.before_one_step = prediction_stats(flight, initial, 1, 1);
  out.after_one_step = prediction_stats(flight, theta, 1, 1);
  out.before_horizon = prediction_stats(flight, initial, M, params.window_stride);
  out.after_horizon = prediction_stats(flight, theta, M, params.window_stride);
  return out;
}

FitResult identify(const Recording& recording, const Params& params, const ParamVec& initial) {
  if (!(params.delay_search_max_s > 0.0)) return fit(align(recording, params.align), params, initial);
  FitResult best;
  bool have = false;
  const int n = static_cast<int>(std::floor(params.delay_search_max_s / params.delay_search_step_s + 1e-9));
  for (int i = 0; i <= n; ++i) {
    Params p = params;
    p.align.command_delay_s = i * params.delay_search_step_s;
    FitResult r = fit(align(recording, p.align), p, initial);
    if (r.usable && (!have || r.final_cost < best.final_cost)) {
      best = std::move(r);
      have = true;
    }
  }
  if (!have) return fit(align(recording, params.align), params, initial);
  return best;
}

std::string format_report(const FitResult& r, int M) {
  std::ostringstream s;
  char line[256];
  s << "data: " << r.valid_intervals << " of " << r.intervals << " odometry intervals used, " << r.windows
    << " windows of " << M << " steps, command delay " << r.command_delay_s << " s\n";
  s << "dropped intervals: " << drop_text(r.dropped) << "\n\n";
  std::snprintf(line, sizeof line, "%-32s %10s %11s %10s  %s\n", "parameter", "initial", "identified", "+-1sigma",
                "note");
  s << line;
  for (int i = 0; i < kNp; ++i) {
    const auto u = static_cast<std::size_t>(i);
    std::string note = r.fixed[u] ? "fixed" : r.at_bound[u] ? "at bound (not excited or outside range)" : "";
    if (!r.fixed[u] && r.covariance_ok && r.stddev[u] > 0.2 * std::max(1e-3, std::abs(r.estimate[u])))
      note += std::string(note.empty() ? "" : "; ") + "poorly determined";
    std::snprintf(line, sizeof line, "%-32s %10.5g %11.5g %10.2g  %s\n", kParamKeys[u], r.initial[u], r.estimate[u],
                  r.stddev[u], note.c_str());
    s << line;
  }
  s << "\nprediction error RMS        one-step before    after   " << M << "-step before    after\n";
  for (int c = 0; c < kNy; ++c) {
    const auto u = static_cast<std::size_t>(c);
    std::snprintf(line, sizeof line, "  %-25s %15.5f %8.5f %14.5f %8.5f\n", kChannelNames[c], r.before_one_step.rms[u],
                  r.after_one_step.rms[u], r.before_horizon.rms[u], r.after_horizon.rms[u]);
    s << line;
  }
  s << "\nceres: " << r.solver_report << "\n";
  s << "cost per window: " << r.initial_cost << " -> " << r.final_cost << (r.usable ? "" : "  (NOT USABLE)") << "\n";
  return s.str();
}

std::string report_json(const FitResult& r, int M) {
  using nlohmann::json;
  const auto stats = [](const ResidualStats& st) {
    json j;
    for (int c = 0; c < kNy; ++c) j[kChannelNames[c]] = st.rms[static_cast<std::size_t>(c)];
    j["samples"] = st.count;  // prediction points per channel the RMS is over
    return j;
  };
  json j;
  for (int i = 0; i < kNp; ++i) {
    const auto u = static_cast<std::size_t>(i);
    j["parameters"][kParamNames[u]] = {{"key", kParamKeys[u]},       {"initial", r.initial[u]},
                                       {"identified", r.estimate[u]}, {"stddev", r.stddev[u]},
                                       {"fixed", r.fixed[u]},         {"at_bound", r.at_bound[u]}};
  }
  j["residual_rms"]["one_step"] = {{"before", stats(r.before_one_step)}, {"after", stats(r.after_one_step)}};
  j["residual_rms"]["horizon"] = {{"steps", M}, {"before", stats(r.before_horizon)}, {"after", stats(r.after_horizon)}};
  j["data"] = {{"intervals", r.intervals},
               {"valid_intervals", r.valid_intervals},
               {"windows", r.windows},
               {"command_delay_s", r.command_delay_s},
               {"dropped",
                {{"outside_window", r.dropped.outside_window},
                 {"low_altitude", r.dropped.low_altitude},
                 {"low_thrust", r.dropped.low_thrust},
                 {"no_command", r.dropped.no_command},
                 {"gap", r.dropped.gap},
                 {"non_finite", r.dropped.non_finite}}}};
  j["solver"] = {{"usable", r.usable},
                 {"iterations", r.iterations},
                 {"initial_cost_per_window", r.initial_cost},
                 {"final_cost_per_window", r.final_cost},
                 {"covariance_ok", r.covariance_ok},
                 {"report", r.solver_report}};
  return j.dump(2);
}

}  // namespace edgefly::identify
