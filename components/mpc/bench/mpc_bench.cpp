// edgefly-mpc-bench: closed-loop solve time, iterations and optimality of the MPC backends (no DDS).
//
// Scenarios (one plan step applied per 10 ms control step, no delay):
//  benign: the plant is the MPC model itself (Eq. 1, forward Euler, yaw integrated from the yaw-rate
//  command), exact state, no wind:
//   circle        steady tracking of the 2 m / 20 s circle at 2 m (0.63 m/s, ~1 degree of tilt), from on it;
//   saturated     repeated 3 m set-point jumps from rest (every 2.5 s between (0,0,2) and (2,-2,3)), so
//                 that tilt and thrust bounds are active during each transient.
//  realistic: the plant is the vehicle simulator core (components/state_publisher/core: the URDF
//  Firefly with its onboard attitude controller, motor lag, rotor and body drag, RK4 at 1 kHz), so the
//  MPC predicts with a model that is not the plant's; wind = steady mean + Ornstein-Uhlenbeck gusts
//  (the state publisher's WindModel, acting through the vehicle's drag); odometry = the vehicle's
//  seeded white noise (see kRealistic* below); references from the reference generator core
//  (min-jerk ramp-in from the start point at rest, then the curve):
//   real-circle   r = 2 m, period 5 s at 2 m (2.5 m/s, 3.2 m/s^2: 18 degrees of tilt, ~23 with the
//                 wind's drag), 2 s ramp-in from the centre;
//   real-helix    the same circle climbing 1 -> 5 m over 20 s;
//   real-figure8  2 m x 1 m, period 7 s (up to 19 degrees), 2 s ramp-in;
//   real-jumps    the set-point jumps of `saturated`, on the vehicle, with wind and noise.
//  These trajectory numbers are ours (the paper gives only the flight durations).
//
// Variants: the same scenario is flown by several controller configurations in lockstep (one step
// of each in turn, the order alternating every step), each with its own plant and the same seeds, so
// that machine noise hits them alike. Per step, a separate fully converged riccati solve (200 SQP
// iterations, tolerance 1e-12, not timed) of the very same problem gives the first-input error, the
// cost loss of the timed plan and, as the check of that reference, projected_gradient_norm() of its
// inputs (refkkt: problem.cpp, independent of the riccati code). The timed plan's own optimality is
// projected_gradient_norm() of its inputs (kkt column).
#include <edgefly/identify/mpc_config.hpp>
#include <edgefly/mpc/controller.hpp>
#include <edgefly/mpc/riccati_solver.hpp>
#include <edgefly/common/stats.hpp>
#include <edgefly/reference_generator/reference_params.hpp>
#include <edgefly/reference_generator/trajectory.hpp>
#include <edgefly/state_publisher/vehicle.hpp>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace {

using namespace edgefly;
using namespace edgefly::mpc;

constexpr double kPi = 3.14159265358979323846;

// The realistic disturbances. Odometry noise like a motion-capture / VIO estimate: 2 cm position,
// 5 cm/s velocity, 0.01 rad attitude (1 sigma, white, per axis; the values of issue 17's probe).
// Wind: 3 m/s steady along x plus 1 m/s gusts (1 sigma per axis, correlation time 2 s).
constexpr double kRealisticPositionStd_m = 0.02;
constexpr double kRealisticVelocityStd_mps = 0.05;
constexpr double kRealisticAttitudeStd_rad = 0.01;
constexpr double kRealisticWindMean_mps = 3.0;
constexpr double kRealisticGustStd_mps = 1.0;
constexpr double kRealisticGustTau_s = 2.0;

using RefFn = std::function<ReferenceSample(double)>;

ReferenceSample slow_circle(double t_s) {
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

/// A fast trajectory of the reference generator core (our numbers, see the header).
reference::Trajectory fast_trajectory(const std::string& type) {
  reference::Params p;
  p.type = type;
  p.ramp.duration_s = 2.0;
  p.start.p_m = {0.0, 0.0, 2.0};
  p.altitude_m = 2.0;
  p.circle.radius_m = 2.0;
  p.circle.period_s = 5.0;
  p.helix.radius_m = 2.0;
  p.helix.period_s = 5.0;
  p.helix.z_start_m = 1.0;
  p.helix.z_end_m = 5.0;
  p.helix.duration_s = 20.0;
  p.figure8.amplitude_x_m = 2.0;
  p.figure8.amplitude_y_m = 1.0;
  p.figure8.period_s = 7.0;
  const auto errors = reference::validate(p);
  if (!errors.empty()) throw std::runtime_error("bench trajectory " + type + ": " + errors.front());
  return reference::Trajectory::from_params(p);
}

class Plant {
 public:
  virtual ~Plant() = default;
  virtual OdometrySample odometry(TimeNs t_ns) = 0;
  virtual void apply(const PlanStep& s, double dt_s) = 0;
  virtual Eigen::Vector3d p_W() const = 0;
  virtual int rejected_commands() const { return 0; }
};

/// The MPC's own model as the plant (benign scenarios).
class ModelPlant final : public Plant {
 public:
  ModelPlant(const Params& p, const Eigen::Vector3d& p0, const Eigen::Vector3d& v0) : model_(Model::from(p)) {
    x_.segment<3>(kPx) = p0;
    x_.segment<3>(kVx) = v0;
  }
  OdometrySample odometry(TimeNs t_ns) override {
    OdometrySample o;
    o.stamp_ns = t_ns;
    o.p_W = x_.segment<3>(kPx);
    o.v_W = x_.segment<3>(kVx);
    o.q_W_B = Eigen::AngleAxisd(yaw_, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(x_[kPitch], Eigen::Vector3d::UnitY()) *
              Eigen::AngleAxisd(x_[kRoll], Eigen::Vector3d::UnitX());
    return o;
  }
  void apply(const PlanStep& s, double dt_s) override {
    model_.set_yaw(yaw_);
    x_ = model_.step(x_, InputVec(s.thrust_mps2, s.roll_rad, s.pitch_rad), dt_s);
    yaw_ = wrap_pi(yaw_ + dt_s * s.yaw_rate_rad_s);
  }
  Eigen::Vector3d p_W() const override { return x_.segment<3>(kPx); }

 private:
  Model model_;
  StateVec x_ = StateVec::Zero();
  double yaw_ = 0.0;
};

/// The vehicle simulator core as the plant (realistic scenarios): model mismatch, wind, noise.
class VehiclePlant final : public Plant {
 public:
  VehiclePlant(const vehicle::VehicleParams& airframe, const Eigen::Vector3d& p0, int seed)
      : mass_kg_(airframe.mass_kg), vehicle_(airframe, sim(p0, seed)) {}
  OdometrySample odometry(TimeNs t_ns) override { return vehicle_.odometry(t_ns); }
  void apply(const PlanStep& s, double dt_s) override {
    AttitudeThrustCommand cmd;
    cmd.roll_rad = s.roll_rad;
    cmd.pitch_rad = s.pitch_rad;
    cmd.yaw_rate_rad_s = s.yaw_rate_rad_s;
    cmd.thrust_n = s.thrust_mps2 * mass_kg_;
    if (!vehicle_.apply(cmd)) ++rejected_;
    vehicle_.advance(dt_s);
  }
  Eigen::Vector3d p_W() const override { return vehicle_.state().p_W; }
  int rejected_commands() const override { return rejected_; }

 private:
  static vehicle::SimParams sim(const Eigen::Vector3d& p0, int seed) {
    vehicle::SimParams s;
    s.start_hovering = true;
    s.initial_p_W = {p0.x(), p0.y(), p0.z()};
    s.wind.mean_W = {kRealisticWindMean_mps, 0.0, 0.0};
    s.wind.gust_std_mps = kRealisticGustStd_mps;
    s.wind.gust_time_constant_s = kRealisticGustTau_s;
    s.wind.seed = seed;
    s.noise.position_std_m = kRealisticPositionStd_m;
    s.noise.velocity_std_mps = kRealisticVelocityStd_mps;
    s.noise.attitude_std_rad = kRealisticAttitudeStd_rad;
    s.noise.seed = seed + 1;
    return s;
  }
  double mass_kg_;
  vehicle::Vehicle vehicle_;
  int rejected_ = 0;
};

/// [us] CPU time of the calling thread: what a solve costs without the preemption of a shared machine.
double thread_cpu_us() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e6 + static_cast<double>(ts.tv_nsec) * 1e-3;
}

double load_average() {
  double l[1] = {0.0};
  return getloadavg(l, 1) == 1 ? l[0] : std::numeric_limits<double>::quiet_NaN();
}

// The statistics every edgefly table uses (NaN, not 0, over no sample).
using stats::percentile;

double max_of(const std::vector<double>& v) { return stats::summarize(v).max; }

nlohmann::json dist(const std::vector<double>& v) {
  const auto num = [](double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); };
  const auto at = v.empty() ? -1 : static_cast<long>(std::max_element(v.begin(), v.end()) - v.begin());
  return {{"count", v.size()}, {"median", num(percentile(v, 0.5))}, {"p99", num(percentile(v, 0.99))},
          {"max", num(max_of(v))}, {"max_at", at}};
}

/// Single-shooting Eq. 2 cost of inputs u from data.x0 (what the plan would do if the model were exact).
double rollout_cost(const ProblemData& d, const std::vector<InputVec>& u, std::vector<StateVec>& x) {
  x[0] = d.x0;
  for (int k = 0; k < d.horizon_steps; ++k)
    x[static_cast<std::size_t>(k + 1)] = d.model.step(x[static_cast<std::size_t>(k)], u[static_cast<std::size_t>(k)], d.dt_s);
  return trajectory_cost(d, x, u);
}

struct Variant {
  std::string name;
  std::vector<std::string> overrides;  // key=value of mpc::Params
};

/// Everything measured for one variant in one scenario.
struct Row {
  std::string backend, scenario, variant;
  bool realistic = false;
  int horizon = 0, steps = 0;
  std::vector<double> times_us, step_cpu_us, iterations, qp_passes, backtracks, u0_err, plan_kkt, cost_loss, solver_kkt;
  std::map<int, int> iteration_histogram;
  int qp_solves = 0, gn_resolves = 0, qp_unsettled = 0;
  double linearise_us = 0, qp_us = 0, line_search_us = 0;
  double max_defect = 0, se = 0, max_err_m = 0;
  int saturated = 0, safe_plans = 0, max_iteration_plans = 0, reference_not_converged = 0, rejected = 0;
  double reference_kkt_max = 0;

  double tracking_rms_m() const { return std::sqrt(se / steps); }
  double mean(const std::vector<double>& v) const {
    double s = 0.0;
    for (double x : v) s += x;
    return v.empty() ? std::numeric_limits<double>::quiet_NaN() : s / static_cast<double>(v.size());
  }
};

struct Lane {
  Variant variant;
  Params params;
  std::unique_ptr<Controller> controller;
  std::unique_ptr<RiccatiSolver> exact;
  std::unique_ptr<Plant> plant;
  std::vector<StateVec> x_scratch;
  Row row;
};

bool is_realistic(const std::string& scenario) { return scenario.rfind("real-", 0) == 0; }

struct Setup {
  Params base;                       // the shipped MPC config (model identified for the Firefly)
  vehicle::VehicleParams airframe;   // the simulated Firefly
  int seed = 7;
};

std::vector<Row> run(const Setup& setup, const std::string& backend, const std::string& scenario, int horizon,
                     int steps, const std::vector<Variant>& variants) {
  const bool realistic = is_realistic(scenario);
  RefFn ref_fn;
  Eigen::Vector3d p0(0.0, 0.0, 2.0), v0 = Eigen::Vector3d::Zero();
  if (scenario == "circle") {
    ref_fn = slow_circle;
    p0 = slow_circle(0.0).p_W;
    v0 = slow_circle(0.0).v_W;
  } else if (scenario == "saturated" || scenario == "real-jumps") {
    ref_fn = jumps;
  } else if (scenario == "real-circle" || scenario == "real-helix" || scenario == "real-figure8") {
    const std::string type = scenario == "real-circle" ? "circle" : scenario == "real-helix" ? "helix" : "figure8";
    const auto traj = std::make_shared<reference::Trajectory>(fast_trajectory(type));
    ref_fn = [traj](double t_s) { return traj->sample(t_s); };
    p0 = ref_fn(0.0).p_W;
  } else {
    throw std::invalid_argument("--scenarios: unknown '" + scenario +
                                "' (circle, saturated, real-circle, real-helix, real-figure8, real-jumps)");
  }

  std::vector<Lane> lanes;
  for (const Variant& v : variants) {
    Lane lane;
    lane.variant = v;
    lane.params = setup.base;
    lane.params.solver = backend;
    lane.params.horizon_steps = horizon;
    lane.params.reference_preview_s =
        std::max(lane.params.reference_preview_s, horizon * lane.params.dt_s + lane.params.max_delay_s);
    params::Table table;
    bind(table, lane.params);
    std::vector<std::string> errors;
    for (const auto& kv : v.overrides)
      for (auto& e : table.set(kv)) errors.push_back(std::move(e));
    if (!errors.empty()) throw params::ConfigError("variant " + v.name + ": " + params::join(errors));
    lane.controller = std::make_unique<Controller>(lane.params);
    lane.exact = std::make_unique<RiccatiSolver>(lane.params);
    lane.exact->set_limits(200, 1e-12);
    if (realistic) lane.plant = std::make_unique<VehiclePlant>(setup.airframe, p0, setup.seed);
    else lane.plant = std::make_unique<ModelPlant>(lane.params, p0, v0);
    lane.x_scratch.assign(static_cast<std::size_t>(horizon + 1), StateVec::Zero());
    lane.row.backend = backend;
    lane.row.scenario = scenario;
    lane.row.variant = v.name;
    lane.row.realistic = realistic;
    lane.row.horizon = horizon;
    lane.row.steps = steps;
    lanes.push_back(std::move(lane));
  }

  const double dt = setup.base.dt_s;
  ReferencePreview ref;
  ref.dt_s = dt;
  std::vector<InputVec> exact_u;
  for (int i = 0; i < steps; ++i) {
    const TimeNs t_ns = s_to_ns(i * dt);
    ref.samples.clear();
    ref.stamp_ns = t_ns;
    const int m = static_cast<int>(std::lround(lanes.front().params.reference_preview_s / dt)) + 1;
    for (int j = 0; j < m; ++j) {
      ReferenceSample s = ref_fn(i * dt + j * dt);
      s.t_ns = t_ns + s_to_ns(j * dt);
      ref.samples.push_back(s);
    }
    for (std::size_t l = 0; l < lanes.size(); ++l) {
      Lane& lane = lanes[(i % 2 == 0) ? l : lanes.size() - 1 - l];  // alternate the order every step
      Row& row = lane.row;
      const OdometrySample odom = lane.plant->odometry(t_ns);
      const double cpu0 = thread_cpu_us();
      const Result& r = lane.controller->step(odom, ref, t_ns, 0.0);
      row.step_cpu_us.push_back(thread_cpu_us() - cpu0);
      const SolveStats& st = r.solve_stats;
      row.times_us.push_back(r.solve_time_us);
      row.iterations.push_back(r.iterations);
      row.iteration_histogram[r.iterations]++;
      row.qp_passes.push_back(st.qp_iterations);
      row.backtracks.push_back(st.line_search_backtracks);
      row.qp_solves += st.qp_solves;
      row.gn_resolves += st.gauss_newton_resolves;
      row.qp_unsettled += st.qp_unsettled;
      row.linearise_us += st.linearise_us;
      row.qp_us += st.qp_us;
      row.line_search_us += st.line_search_us;
      if (std::isfinite(st.kkt_residual)) row.solver_kkt.push_back(st.kkt_residual);
      row.max_defect = std::max(row.max_defect, r.max_defect);
      row.safe_plans += r.status == Status::kSafePlan;
      row.max_iteration_plans += r.status == Status::kMaxIterations;

      // Untimed reference: the same problem solved to 1e-12.
      const ProblemData& d = lane.controller->problem();
      lane.exact->shift(1);
      const SolveStats es = lane.exact->solve(d);
      row.reference_not_converged += es.converged ? 0 : 1;
      row.reference_kkt_max = std::max(row.reference_kkt_max, projected_gradient_norm(d, lane.exact->inputs()));
      if (r.status != Status::kSafePlan) {
        const auto& u = lane.controller->solver().inputs();
        row.u0_err.push_back((u[0] - lane.exact->inputs()[0]).cwiseAbs().maxCoeff());
        row.plan_kkt.push_back(projected_gradient_norm(d, u));
        const double j_opt = rollout_cost(d, lane.exact->inputs(), lane.x_scratch);
        const double j_plan = rollout_cost(d, u, lane.x_scratch);
        row.cost_loss.push_back((j_plan - j_opt) / std::max(j_opt, 1e-12));
      }
      bool sat = false;
      for (const InputVec& u : lane.exact->inputs())
        sat = sat || ((u - d.u_min).array() < 1e-9).any() || ((d.u_max - u).array() < 1e-9).any();
      row.saturated += sat;

      lane.plant->apply(r.plan[0], dt);
      const double e = (lane.plant->p_W() - ref_fn((i + 1) * dt).p_W).norm();
      row.se += e * e;
      row.max_err_m = std::max(row.max_err_m, e);
    }
  }
  std::vector<Row> rows;
  for (Lane& lane : lanes) {
    lane.row.rejected = lane.plant->rejected_commands();
    rows.push_back(std::move(lane.row));
  }
  return rows;
}

std::vector<std::string> split(const std::string& s, char sep = ',') {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string item; std::getline(ss, item, sep);)
    if (!item.empty()) out.push_back(item);
  return out;
}

/// "name" or "name:key=value,key=value".
Variant parse_variant(const std::string& text) {
  Variant v;
  const auto colon = text.find(':');
  v.name = text.substr(0, colon);
  if (v.name.empty()) throw std::invalid_argument("--variant '" + text + "': needs a name (NAME[:key=value,...])");
  if (colon != std::string::npos) {
    // Split on commas that start a new key=value (a list value such as [1, 2] keeps its commas).
    std::string current;
    int depth = 0;
    for (char c : text.substr(colon + 1)) {
      if (c == '[') ++depth;
      if (c == ']') --depth;
      if (c == ',' && depth == 0) {
        if (!current.empty()) v.overrides.push_back(current);
        current.clear();
      } else {
        current += c;
      }
    }
    if (!current.empty()) v.overrides.push_back(current);
  }
  return v;
}

void print_header() {
  std::printf("%-7s %-12s %4s %-8s | %7s %7s %7s | %5s %3s | %6s %5s | %8s %8s | %8s %8s | %8s | %5s %7s %7s | %3s %4s | %7s\n",
              "backend", "scenario", "N", "variant", "med_us", "p99_us", "max_us", "iters", "max", "qp/slv", "bt/sv",
              "u0e_p99", "u0e_max", "kkt_p99", "kkt_max", "loss_p99", "sat%", "rms_m", "maxe_m", "sfe", "mxit",
              "refkkt");
}

void print_row(const Row& r) {
  std::printf(
      "%-7s %-12s %4d %-8s | %7.1f %7.1f %7.1f | %5.2f %3.0f | %6.2f %5.2f | %8.1e %8.1e | %8.1e %8.1e | %8.1e | %5.1f "
      "%7.4f %7.4f | %3d %4d | %7.1e\n",
      r.backend.c_str(), r.scenario.c_str(), r.horizon, r.variant.c_str(), percentile(r.times_us, 0.5),
      percentile(r.times_us, 0.99), max_of(r.times_us), r.mean(r.iterations), max_of(r.iterations),
      r.mean(r.qp_passes), r.mean(r.backtracks), percentile(r.u0_err, 0.99), max_of(r.u0_err),
      percentile(r.plan_kkt, 0.99), max_of(r.plan_kkt), percentile(r.cost_loss, 0.99),
      100.0 * r.saturated / r.steps, r.tracking_rms_m(), r.max_err_m, r.safe_plans, r.max_iteration_plans,
      r.reference_kkt_max);
}

std::string histogram_text(const std::map<int, int>& h) {
  std::string s;
  for (const auto& [it, n] : h) s += (s.empty() ? "" : " ") + std::to_string(it) + ":" + std::to_string(n);
  return s;
}

void print_time_split(const Row& r) {
  const double n = r.steps;
  const double total = [&] {
    double s = 0;
    for (double t : r.times_us) s += t;
    return s / n;
  }();
  const double lin = r.linearise_us / n, qp = r.qp_us / n, ls = r.line_search_us / n;
  std::printf("  %-12s %4d %-8s | cpu med %5.1f p99 %6.1f max %6.1f us | wall mean %6.1f us = linearise %5.1f + QP "
              "%6.1f + line search %5.1f + other %5.1f | per solve: QPs %.2f (GN re-solves %.3f, unsettled %.3f), "
              "Riccati passes %.2f (max %.0f), backtracks %.2f (max %.0f) | solver KKT p99 %.1e | SQP iterations %s\n",
              r.scenario.c_str(), r.horizon, r.variant.c_str(), percentile(r.step_cpu_us, 0.5),
              percentile(r.step_cpu_us, 0.99), max_of(r.step_cpu_us), total, lin, qp, ls, total - lin - qp - ls,
              r.qp_solves / n, r.gn_resolves / n, r.qp_unsettled / n, r.mean(r.qp_passes), max_of(r.qp_passes),
              r.mean(r.backtracks), max_of(r.backtracks), percentile(r.solver_kkt, 0.99),
              histogram_text(r.iteration_histogram).c_str());
}

nlohmann::json row_json(const Row& r) {
  const double n = r.steps;
  return {{"backend", r.backend},
          {"scenario", r.scenario},
          {"realistic", r.realistic},
          {"variant", r.variant},
          {"horizon_steps", r.horizon},
          {"steps", r.steps},
          {"solve_time_us", dist(r.times_us)},
          {"controller_step_cpu_us", dist(r.step_cpu_us)},
          {"iterations", {{"mean", r.mean(r.iterations)}, {"max", max_of(r.iterations)},
                          {"histogram", [&] {
                             nlohmann::json h = nlohmann::json::object();
                             for (const auto& [it, c] : r.iteration_histogram) h[std::to_string(it)] = c;
                             return h;
                           }()}}},
          {"time_split_us_per_solve",
           {{"linearise", r.linearise_us / n}, {"qp", r.qp_us / n}, {"line_search", r.line_search_us / n}}},
          {"qp", {{"solves_per_solve", r.qp_solves / n}, {"gauss_newton_resolves", r.gn_resolves},
                  {"unsettled", r.qp_unsettled}, {"riccati_passes", dist(r.qp_passes)},
                  {"riccati_passes_mean", r.mean(r.qp_passes)}}},
          {"line_search_backtracks", {{"mean", r.mean(r.backtracks)}, {"max", max_of(r.backtracks)}}},
          {"first_input_error", dist(r.u0_err)},
          {"plan_kkt_residual", dist(r.plan_kkt)},
          {"solver_kkt_residual", dist(r.solver_kkt)},
          {"relative_cost_loss", dist(r.cost_loss)},
          {"max_defect", r.max_defect},
          {"saturated_fraction", r.saturated / n},
          {"tracking_rms_m", r.tracking_rms_m()},
          {"tracking_max_m", r.max_err_m},
          {"safe_plans", r.safe_plans},
          {"max_iteration_plans", r.max_iteration_plans},
          {"rejected_commands", r.rejected},
          {"reference_not_converged", r.reference_not_converged},
          {"reference_kkt_max", r.reference_kkt_max}};
}

// The target of issue 17 on the realistic scenarios at N = 100 (riccati), computed from this run.
constexpr double kTargetMedian_us = 200.0, kTargetP99_us = 500.0, kTargetMax_us = 1500.0;
constexpr double kTargetTrackingRatio = 1.05;

nlohmann::json target_verdicts(const std::vector<Row>& rows, const std::vector<Variant>& variants,
                               const std::string& baseline) {
  nlohmann::json out = nlohmann::json::array();
  std::printf("\nTarget (realistic scenarios pooled, riccati, N = 100): median <= %.0f us, p99 <= %.0f us, max <= %.0f "
              "us, tracking RMS <= %.2f x variant '%s' in every realistic scenario of this run\n",
              kTargetMedian_us, kTargetP99_us, kTargetMax_us, kTargetTrackingRatio, baseline.c_str());
  for (const Variant& v : variants) {
    std::vector<double> pooled, pooled_cpu;
    std::vector<std::string> failures;
    nlohmann::json ratios = nlohmann::json::object();
    int scenarios = 0;
    for (const Row& r : rows) {
      if (!r.realistic || r.backend != "riccati" || r.horizon != 100 || r.variant != v.name) continue;
      ++scenarios;
      pooled.insert(pooled.end(), r.times_us.begin(), r.times_us.end());
      pooled_cpu.insert(pooled_cpu.end(), r.step_cpu_us.begin(), r.step_cpu_us.end());
      for (const Row& b : rows)
        if (b.realistic && b.backend == r.backend && b.horizon == r.horizon && b.scenario == r.scenario &&
            b.variant == baseline) {
          const double ratio = r.tracking_rms_m() / b.tracking_rms_m();
          ratios[r.scenario] = ratio;
          if (!(ratio <= kTargetTrackingRatio))
            failures.push_back(r.scenario + " tracking " + std::to_string(ratio) + " x " + baseline);
        }
    }
    if (scenarios == 0) continue;
    const double med = percentile(pooled, 0.5), p99 = percentile(pooled, 0.99), mx = max_of(pooled);
    if (!(med <= kTargetMedian_us)) failures.push_back("median " + std::to_string(med) + " us");
    if (!(p99 <= kTargetP99_us)) failures.push_back("p99 " + std::to_string(p99) + " us");
    if (!(mx <= kTargetMax_us)) failures.push_back("max " + std::to_string(mx) + " us");
    if (ratios.empty() && v.name != baseline) failures.push_back("no baseline '" + baseline + "' rows to compare tracking");
    const bool met = failures.empty();
    std::string why;
    for (const auto& f : failures) why += (why.empty() ? "" : "; ") + f;
    std::printf("  %-8s median %6.1f us, p99 %6.1f us, max %7.1f us over %zu solves in %d scenarios: %s%s\n"
                "           (thread CPU time of the whole controller step, preemption excluded: median %.1f us, p99 "
                "%.1f us, max %.1f us)\n",
                v.name.c_str(), med, p99, mx, pooled.size(), scenarios, met ? "target met" : "target NOT met: ",
                why.c_str(), percentile(pooled_cpu, 0.5), percentile(pooled_cpu, 0.99), max_of(pooled_cpu));
    out.push_back({{"variant", v.name}, {"median_us", med}, {"p99_us", p99}, {"max_us", mx},
                   {"step_cpu_us", dist(pooled_cpu)},
                   {"solves", pooled.size()}, {"tracking_ratio_to_baseline", ratios}, {"met", met},
                   {"failures", failures}});
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"edgefly MPC benchmark: closed-loop solve time, iterations and optimality per backend, scenario, "
               "horizon and solver variant (variants fly in lockstep, alternating)"};
  int steps = 1000;
  std::string backends = "riccati", horizons = "100",
              scenarios = "circle,saturated,real-circle,real-helix,real-figure8,real-jumps", json_path;
  std::string mpc_config = EDGEFLY_BENCH_MPC_CONFIG, urdf = EDGEFLY_BENCH_URDF, baseline = "sqp";
  std::vector<std::string> variant_texts, sets;
  Setup setup;
  app.add_option("--steps", steps, "closed-loop steps per scenario (10 ms each)")->check(CLI::Range(10, 1000000))
      ->capture_default_str();
  app.add_option("--backends", backends, "comma-separated: riccati,ceres")->capture_default_str();
  app.add_option("--horizons", horizons, "comma-separated horizon lengths N")->capture_default_str();
  app.add_option("--scenarios", scenarios,
                 "comma-separated: circle,saturated (benign) real-circle,real-helix,real-figure8,real-jumps (realistic)")
      ->capture_default_str();
  app.add_option("--variant", variant_texts,
                 "NAME[:key=value,...] a controller configuration (mpc keys, e.g. solver_options.scheme=rti); "
                 "repeatable, flown in lockstep (default: sqp and rti)");
  app.add_option("--baseline", baseline, "variant the tracking of the others is compared with")->capture_default_str();
  app.add_option("--set", sets, "key=value for every variant (mpc keys), repeatable");
  app.add_option("--mpc-config", mpc_config, "MPC config whose mpc keys (model, weights, ...) every run starts from")
      ->capture_default_str();
  app.add_option("--urdf", urdf, "airframe of the realistic plant")->capture_default_str();
  app.add_option("--seed", setup.seed, "seed of the wind gusts and the odometry noise")->capture_default_str();
  app.add_option("--json", json_path, "write the results as JSON to this path");
  CLI11_PARSE(app, argc, argv);

  try {
    std::ifstream in(mpc_config);
    if (!in) throw std::runtime_error("--mpc-config: cannot read " + mpc_config);
    std::stringstream text;
    text << in.rdbuf();
    setup.base = identify::mpc_params_from_yaml(text.str(), mpc_config);
    setup.airframe = vehicle::load_urdf_file(urdf);
    std::vector<Variant> variants;
    for (const auto& t : variant_texts) variants.push_back(parse_variant(t));
    if (variants.empty()) variants = {parse_variant("sqp:solver_options.scheme=sqp"), parse_variant("rti:solver_options.scheme=rti")};
    for (auto& v : variants) v.overrides.insert(v.overrides.begin(), sets.begin(), sets.end());

    std::printf("edgefly-mpc-bench: model from %s (drag [%g, %g, %g] 1/s, K [%g, %g], tau [%g, %g] s, s %g), %d steps\n",
                mpc_config.c_str(), setup.base.drag_coefficients_1ps[0], setup.base.drag_coefficients_1ps[1],
                setup.base.drag_coefficients_1ps[2], setup.base.roll_gain, setup.base.pitch_gain,
                setup.base.roll_time_constant_s, setup.base.pitch_time_constant_s, setup.base.thrust_scale, steps);
    for (const auto& v : variants) {
      std::string o;
      for (const auto& kv : v.overrides) o += (o.empty() ? "" : " ") + kv;
      std::printf("  variant %-8s %s\n", v.name.c_str(), o.empty() ? "(config as is)" : o.c_str());
    }
    const double load_start = load_average();
    std::printf("load average (1 min) at the start: %.2f on %u cores\n", load_start, std::thread::hardware_concurrency());
    std::vector<Row> rows;
    print_header();
    for (const auto& b : split(backends))
      for (const auto& sc : split(scenarios))
        for (const auto& h : split(horizons)) {
          for (Row& r : run(setup, b, sc, std::stoi(h), steps, variants)) {
            print_row(r);
            rows.push_back(std::move(r));
          }
          std::fflush(stdout);
        }
    std::printf("\nWhere the time goes (riccati; means per solve):\n");
    for (const Row& r : rows)
      if (r.backend == "riccati") print_time_split(r);
    const nlohmann::json verdicts = target_verdicts(rows, variants, baseline);
    const double load_end = load_average();
    std::printf("load average (1 min) at the end: %.2f (wall-clock p99 and max are preemption above ~1 per core)\n",
                load_end);
    if (!json_path.empty()) {
      nlohmann::json out = nlohmann::json::array();
      for (const auto& r : rows) out.push_back(row_json(r));
      std::ofstream f(json_path);
      if (!f) throw std::runtime_error("--json: cannot write " + json_path);
      f << nlohmann::json{{"benchmark", "edgefly-mpc-bench"}, {"dt_s", setup.base.dt_s}, {"mpc_config", mpc_config},
                          {"seed", setup.seed},
                          {"load_average", {{"start", load_start}, {"end", load_end}}}, {"results", out}, {"target", verdicts}}
                   .dump(2)
        << "\n";
    }
  } catch (const std::exception& e) {
    std::cerr << "edgefly-mpc-bench: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
