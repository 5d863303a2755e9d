// edgefly-mpc-bench: closed-loop solve time and accuracy of the MPC backends (no DDS).
//
// The plant is the MPC model itself (Eq. 1, forward Euler, yaw integrated from the yaw-rate command),
// one plan step applied per control step, no delay. Scenarios:
//   circle     steady tracking of the paper's circle (radius 2 m, period 20 s, altitude 2 m), starting on it;
//   saturated  repeated 3 m set-point jumps from rest (every 2.5 s between (0,0,2) and (2,-2,3)),
//              so that tilt and thrust bounds are active during each transient.
// Per step, a separate fully converged riccati solve (200 SQP iterations, tolerance 1e-12, not
// timed) of the very same problem gives the first-input error of the timed solve; its optimality is
// checked independently of the riccati code by projected_gradient_norm (column refkkt, the largest
// over all steps).
#include <edgefly/mpc/controller.hpp>
#include <edgefly/mpc/riccati_solver.hpp>
#include <edgefly/recorder/stats.hpp>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

namespace {

using namespace edgefly;
using namespace edgefly::mpc;

constexpr double kPi = 3.14159265358979323846;

ReferenceSample circle(double t_s) {
  const double r = 2.0, w = 2.0 * kPi / 20.0;
  ReferenceSample s;
  s.p_W = {r * std::cos(w * t_s), r * std::sin(w * t_s), 2.0};
  s.v_W = {-r * w * std::sin(w * t_s), r * w * std::cos(w * t_s), 0.0};
  s.a_W = {-r * w * w * std::cos(w * t_s), -r * w * w * std::sin(w * t_s), 0.0};
  return s;
}

ReferenceSample jumps(double t_s) {
  ReferenceSample s;
  const bool at_b = static_cast<long>(std::floor(t_s / 2.5)) % 2 == 0;
  s.p_W = at_b ? Eigen::Vector3d(2.0, -2.0, 3.0) : Eigen::Vector3d(0.0, 0.0, 2.0);
  return s;
}

struct Plant {
  Model model;
  StateVec x = StateVec::Zero();
  double yaw = 0.0;
  TimeNs t_ns = 0;
  OdometrySample odometry() const {
    OdometrySample o;
    o.stamp_ns = t_ns;
    o.p_W = x.segment<3>(kPx);
    o.v_W = x.segment<3>(kVx);
    o.q_W_B = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(x[kPitch], Eigen::Vector3d::UnitY()) *
              Eigen::AngleAxisd(x[kRoll], Eigen::Vector3d::UnitX());
    return o;
  }
  void apply(const PlanStep& s, double dt) {
    model.set_yaw(yaw);
    x = model.step(x, InputVec(s.thrust_mps2, s.roll_rad, s.pitch_rad), dt);
    yaw = wrap_pi(yaw + dt * s.yaw_rate_rad_s);
    t_ns += s_to_ns(dt);
  }
};

struct Row {
  std::string backend, scenario;
  int horizon = 0, steps = 0;
  double median_us = 0, p99_us = 0, max_us = 0, mean_iterations = 0, max_defect = 0;
  double input_err_median = 0, input_err_p99 = 0, input_err_max = 0;  // NaN when every plan was a safe plan
  std::size_t input_err_samples = 0;                                   // plans the first-input error is over
  double saturated_fraction = 0, tracking_rms_m = 0;
  int safe_plans = 0, max_iteration_plans = 0, reference_not_converged = 0;
  double reference_kkt_max = 0;  // largest projected gradient of the reference solves (problem.cpp, independent of riccati)
};

Row run(const std::string& backend, const std::string& scenario, int horizon, int steps) {
  Params p;
  p.solver = backend;
  p.horizon_steps = horizon;
  p.reference_preview_s = std::max(p.reference_preview_s, horizon * p.dt_s + p.max_delay_s);
  Controller controller(p);
  RiccatiSolver exact(p);
  exact.set_limits(200, 1e-12);

  const auto ref_fn = scenario == "circle" ? circle : jumps;
  Plant plant{Model::from(p)};
  if (scenario == "circle") {
    plant.x.segment<3>(kPx) = circle(0.0).p_W;
    plant.x.segment<3>(kVx) = circle(0.0).v_W;
  } else {
    plant.x.segment<3>(kPx) = Eigen::Vector3d(0.0, 0.0, 2.0);
  }

  Row row;
  row.backend = backend;
  row.scenario = scenario;
  row.horizon = horizon;
  row.steps = steps;
  std::vector<double> times, errs;
  double iters = 0.0, se = 0.0;
  int saturated = 0;
  ReferencePreview ref;
  ref.dt_s = p.dt_s;
  for (int i = 0; i < steps; ++i) {
    // Reference preview at 100 Hz from now on.
    ref.samples.clear();
    ref.stamp_ns = plant.t_ns;
    const int m = static_cast<int>(std::lround(p.reference_preview_s / p.dt_s)) + 1;
    for (int j = 0; j < m; ++j) {
      ReferenceSample s = ref_fn(ns_to_s(plant.t_ns) + j * p.dt_s);
      s.t_ns = plant.t_ns + s_to_ns(j * p.dt_s);
      ref.samples.push_back(s);
    }
    const Result& r = controller.step(plant.odometry(), ref, plant.t_ns, 0.0);
    times.push_back(r.solve_time_us);
    iters += r.iterations;
    row.max_defect = std::max(row.max_defect, r.max_defect);
    row.safe_plans += r.status == Status::kSafePlan;
    row.max_iteration_plans += r.status == Status::kMaxIterations;

    // Untimed reference: the same problem solved to 1e-12.
    exact.shift(1);
    const SolveStats es = exact.solve(controller.problem());
    row.reference_not_converged += es.converged ? 0 : 1;
    row.reference_kkt_max = std::max(row.reference_kkt_max, projected_gradient_norm(controller.problem(), exact.inputs()));
    if (r.status != Status::kSafePlan) {
      const InputVec u0(r.plan[0].thrust_mps2, r.plan[0].roll_rad, r.plan[0].pitch_rad);
      errs.push_back((u0 - exact.inputs()[0]).cwiseAbs().maxCoeff());
    }
    bool sat = false;
    const ProblemData& d = controller.problem();
    for (const InputVec& u : exact.inputs())
      sat = sat || ((u - d.u_min).array() < 1e-9).any() || ((d.u_max - u).array() < 1e-9).any();
    saturated += sat;

    plant.apply(r.plan[0], p.dt_s);
    const double e = (plant.x.segment<3>(kPx) - ref_fn(ns_to_s(plant.t_ns)).p_W).norm();
    se += e * e;
  }
  const recorder::Stats ts = recorder::summarize(times), es = recorder::summarize(errs);
  row.median_us = ts.median;
  row.p99_us = ts.p99;
  row.max_us = ts.max;
  row.mean_iterations = iters / steps;
  row.input_err_median = es.median;
  row.input_err_p99 = es.p99;
  row.input_err_max = es.max;
  row.input_err_samples = es.count;
  row.saturated_fraction = static_cast<double>(saturated) / steps;
  row.tracking_rms_m = std::sqrt(se / steps);
  return row;
}

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string item; std::getline(ss, item, ',');)
    if (!item.empty()) out.push_back(item);
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"edgefly MPC benchmark: closed-loop solve time and accuracy per backend and horizon"};
  int steps = 1000;
  std::string backends = "riccati,ceres", horizons = "20,50,100,200", scenarios = "circle,saturated", json_path;
  app.add_option("--steps", steps, "closed-loop steps per scenario (10 ms each)")->check(CLI::Range(10, 1000000));
  app.add_option("--backends", backends, "comma-separated: riccati,ceres");
  app.add_option("--horizons", horizons, "comma-separated horizon lengths N");
  app.add_option("--scenarios", scenarios, "comma-separated: circle,saturated");
  app.add_option("--json", json_path, "write the results as JSON to this path");
  CLI11_PARSE(app, argc, argv);

  try {
    std::vector<Row> rows;
    std::printf("%-8s %-10s %4s %6s | %9s %9s %9s | %6s | %9s | %9s %9s | %5s %8s %4s %4s | %8s\n", "backend",
                "scenario", "N", "steps", "median_us", "p99_us", "max_us", "iters", "maxdefect", "u0err_p99",
                "u0err_max", "sat%", "rms_m", "safe", "maxit", "refkkt");
    for (const auto& b : split(backends))
      for (const auto& sc : split(scenarios))
        for (const auto& h : split(horizons)) {
          const Row r = run(b, sc, std::stoi(h), steps);
          rows.push_back(r);
          std::printf(
              "%-8s %-10s %4d %6d | %9.1f %9.1f %9.1f | %6.2f | %9.2e | %9.2e %9.2e | %5.1f %8.4f %4d %4d | %8.1e\n",
              r.backend.c_str(), r.scenario.c_str(), r.horizon, r.steps, r.median_us, r.p99_us, r.max_us,
              r.mean_iterations, r.max_defect, r.input_err_p99, r.input_err_max, 100.0 * r.saturated_fraction,
              r.tracking_rms_m, r.safe_plans, r.max_iteration_plans, r.reference_kkt_max);
          std::fflush(stdout);
        }
    if (!json_path.empty()) {
      nlohmann::json out = nlohmann::json::array();
      for (const auto& r : rows)
        out.push_back({{"backend", r.backend}, {"scenario", r.scenario}, {"horizon_steps", r.horizon},
                       {"steps", r.steps}, {"solve_time_us", {{"median", r.median_us}, {"p99", r.p99_us}, {"max", r.max_us}}},
                       {"mean_iterations", r.mean_iterations}, {"max_defect", r.max_defect},
                       {"first_input_error", {{"count", r.input_err_samples}, {"median", r.input_err_median},
                                                {"p99", r.input_err_p99}, {"max", r.input_err_max}}},
                       {"saturated_fraction", r.saturated_fraction}, {"tracking_rms_m", r.tracking_rms_m},
                       {"safe_plans", r.safe_plans}, {"max_iteration_plans", r.max_iteration_plans},
                       {"reference_not_converged", r.reference_not_converged},
                       {"reference_kkt_max", r.reference_kkt_max}});
      std::ofstream f(json_path);
      if (!f) throw std::runtime_error("--json: cannot write " + json_path);
      f << nlohmann::json{{"benchmark", "edgefly-mpc-bench"}, {"dt_s", 0.01}, {"results", out}}.dump(2) << "\n";
    }
  } catch (const std::exception& e) {
    std::cerr << "edgefly-mpc-bench: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
