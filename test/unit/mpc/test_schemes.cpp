// The riccati backend's two schemes (solver_options.scheme): "sqp" iterates to tolerance, "rti" takes
// one SQP iteration per sample and reports the KKT residual of its plan. Closed loops against the
// model with seeded odometry noise (what makes sqp need ~3 iterations per sample) and set-point jumps.
#include "mpc_test_support.hpp"

#include <edgefly/common/stats.hpp>
#include <edgefly/mpc/controller.hpp>
#include <edgefly/mpc/riccati_solver.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

namespace edgefly::mpc {
namespace {

using test::Plant;

/// Fast circle: r = 2 m, period 5 s (2.5 m/s, 3.2 m/s^2, ~18 degrees of tilt).
ReferenceSample fast_circle(double t_s) {
  const double r = 2.0, w = 2.0 * test::kPi / 5.0;
  ReferenceSample s;
  s.p_W = {r * std::cos(w * t_s), r * std::sin(w * t_s), 2.0};
  s.v_W = {-r * w * std::sin(w * t_s), r * w * std::cos(w * t_s), 0.0};
  s.a_W = {-r * w * w * std::cos(w * t_s), -r * w * w * std::sin(w * t_s), 0.0};
  return s;
}

ReferenceSample jumps(double t_s) {
  return test::setpoint(static_cast<long>(std::floor(t_s / 2.5)) % 2 == 0 ? Eigen::Vector3d(2.0, -2.0, 3.0)
                                                                            : Eigen::Vector3d(0.0, 0.0, 2.0));
}

struct LoopResult {
  std::vector<int> iterations;
  std::vector<bool> cold;           // SolveStats::cold_start
  std::vector<double> u0_error;     // max-norm first-input error vs a solve to 1e-12
  std::vector<double> solver_kkt;   // SolveStats::kkt_residual (NaN when not computed)
  std::vector<double> kkt_of_ok;    // projected_gradient_norm() of the plans with status OK
  int ok = 0, max_iterations = 0, safe = 0;
  double rms_m = 0.0;
};

/// Closed loop against the model: odometry with white noise (2 cm, 5 cm/s, 0.01 rad; seeded; 0 = exact),
/// one plan step applied per control step.
LoopResult fly(const Params& p, const std::function<ReferenceSample(double)>& ref_fn, int steps, double noise) {
  Plant plant(p);
  plant.x = test::hover_state(ref_fn(0.0).p_W);
  plant.x.segment<3>(kVx) = ref_fn(0.0).v_W;  // on the curve (not at rest), level
  Controller c(p);
  RiccatiSolver exact(p);
  exact.set_limits(200, 1e-12);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n01;
  LoopResult out;
  double se = 0.0;
  for (int i = 0; i < steps; ++i) {
    const auto ref = test::preview(ref_fn, plant.t_ns, p.dt_s, p.reference_preview_s);
    OdometrySample o = plant.odometry();
    for (int k = 0; k < 3; ++k) {
      o.p_W[k] += noise * 0.02 * n01(rng);
      o.v_W[k] += noise * 0.05 * n01(rng);
    }
    o.q_W_B = o.q_W_B * Eigen::AngleAxisd(noise * 0.01 * n01(rng), Eigen::Vector3d::UnitX()) *
              Eigen::AngleAxisd(noise * 0.01 * n01(rng), Eigen::Vector3d::UnitY());
    const Result& r = c.step(o, ref, plant.t_ns, 0.0);
    out.iterations.push_back(r.iterations);
    out.cold.push_back(r.solve_stats.cold_start);
    out.solver_kkt.push_back(r.solve_stats.kkt_residual);
    out.ok += r.status == Status::kOk;
    out.max_iterations += r.status == Status::kMaxIterations;
    out.safe += r.status == Status::kSafePlan;
    exact.shift(1);
    EXPECT_TRUE(exact.solve(c.problem()).converged) << "step " << i;
    out.u0_error.push_back((c.solver().inputs()[0] - exact.inputs()[0]).cwiseAbs().maxCoeff());
    if (r.status == Status::kOk) out.kkt_of_ok.push_back(projected_gradient_norm(c.problem(), c.solver().inputs()));
    plant.apply(r.plan[0], p.dt_s);
    se += (plant.x.segment<3>(kPx) - ref_fn(ns_to_s(plant.t_ns)).p_W).squaredNorm();
  }
  out.rms_m = std::sqrt(se / steps);
  return out;
}

Params with_scheme(const std::string& scheme) {
  Params p;
  p.scheme = scheme;
  return p;
}

using stats::percentile;  // the one percentile (NaN over no sample: the EXPECT_LTs below then fail)

TEST(MpcSchemes, RtiTakesOneIterationPerSampleAndReportsTheKktResidualOfItsPlan) {
  const Params rti = with_scheme("rti");
  const LoopResult r = fly(rti, fast_circle, 400, 1.0);
  EXPECT_EQ(r.safe, 0);
  // The first solve is a cold start (hover seed): iterated to tolerance. Every later one: one iteration.
  EXPECT_TRUE(r.cold[0]);
  for (std::size_t i = 1; i < r.iterations.size(); ++i) {
    EXPECT_FALSE(r.cold[i]) << "step " << i;
    EXPECT_EQ(r.iterations[i], 1) << "step " << i;
    EXPECT_TRUE(std::isfinite(r.solver_kkt[i]) && r.solver_kkt[i] >= 0.0) << "step " << i;
  }
  // Positive control: the same noisy loop makes sqp iterate more than once per sample.
  const LoopResult s = fly(with_scheme("sqp"), fast_circle, 400, 1.0);
  double sqp_mean = 0.0;
  for (int it : s.iterations) sqp_mean += it / static_cast<double>(s.iterations.size());
  EXPECT_GT(sqp_mean, 1.5) << "the noise does not stress sqp: this test would show nothing";
}

TEST(MpcSchemes, RtiPlanMarkedOkIsAKktPointAndTheRestIsMaxIterations) {
  // Exact state on the slow circle: one iteration from the shifted optimum is converged (OK); with
  // noise most plans are not (MAX_ITERATIONS, still usable). An OK plan must pass the independent
  // optimality check (single-shooting projected gradient, problem.cpp).
  const LoopResult quiet = fly(with_scheme("rti"), test::circle, 300, 0.0);
  EXPECT_GT(quiet.ok, 250);
  ASSERT_FALSE(quiet.kkt_of_ok.empty());
  for (double g : quiet.kkt_of_ok) EXPECT_LT(g, 1e-4);
  const LoopResult noisy = fly(with_scheme("rti"), fast_circle, 300, 1.0);
  EXPECT_GT(noisy.max_iterations, 150);
  EXPECT_EQ(noisy.ok + noisy.max_iterations, 300);
  for (double g : noisy.kkt_of_ok) EXPECT_LT(g, 1e-4);
}

TEST(MpcSchemes, RtiOptimalityLossIsBoundedAndTrackingMatchesSqp) {
  // Noisy fast circle and noisy set-point jumps (tilt and thrust bounds active): the one-iteration
  // plans stay near the optimum of their problem, and the closed loop tracks within 5 % of sqp's.
  for (const auto& [name, ref_fn] : std::vector<std::pair<const char*, std::function<ReferenceSample(double)>>>{
           {"fast circle", fast_circle}, {"jumps", jumps}}) {
    const LoopResult rti = fly(with_scheme("rti"), ref_fn, 600, 1.0);
    const LoopResult sqp = fly(with_scheme("sqp"), ref_fn, 600, 1.0);
    std::printf("%s: first-input error median %.2e p90 %.2e (sqp %.2e); RMS rti %.4f m, sqp %.4f m\n", name,
                percentile(rti.u0_error, 0.5), percentile(rti.u0_error, 0.9), percentile(sqp.u0_error, 0.9), rti.rms_m,
                sqp.rms_m);
    EXPECT_LT(percentile(sqp.u0_error, 0.9), 1e-4) << name;
    EXPECT_LT(percentile(rti.u0_error, 0.5), 5e-2) << name;
    EXPECT_LE(rti.rms_m, 1.05 * sqp.rms_m) << name;
  }
}

TEST(MpcSchemes, SetLimitsIteratesToToleranceWhateverTheScheme) {
  // The bench's and the tests' reference solves build a RiccatiSolver from the controller's params:
  // set_limits() must make it converge even when those params say rti.
  const Params p = with_scheme("rti");
  RiccatiSolver one(p), exact(p);
  exact.set_limits(200, 1e-12);
  // Hover at (0, 0, 2) (cold start, converged by both), then a 3 m jump of the set point, warm started.
  const ProblemData hover = test::setpoint_problem(p, test::hover_state({0, 0, 2}), {0.0, 0.0, 2.0});
  const SolveStats c1 = one.solve(hover), ce = exact.solve(hover);
  EXPECT_TRUE(c1.cold_start && ce.cold_start && c1.converged && ce.converged);
  const ProblemData d = test::setpoint_problem(p, test::hover_state({0, 0, 2}), {3.0, -2.0, 3.0});
  one.shift(1);
  exact.shift(1);
  const SolveStats s1 = one.solve(d);
  const SolveStats se = exact.solve(d);
  EXPECT_FALSE(s1.cold_start);
  EXPECT_EQ(s1.iterations, 1);
  EXPECT_FALSE(s1.converged);
  EXPECT_TRUE(std::isfinite(s1.kkt_residual));
  EXPECT_TRUE(se.converged);
  EXPECT_GT(se.iterations, 1);
  EXPECT_LT(projected_gradient_norm(d, exact.inputs()), 1e-6);
}

TEST(MpcSchemes, SchemeIsValidatedNamingTheKey) {
  Params p;
  p.scheme = "newton";
  const auto errors = validate(p);
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_NE(errors[0].find("solver_options.scheme"), std::string::npos) << errors[0];
  p.scheme = "rti";
  EXPECT_TRUE(validate(p).empty());
}

}  // namespace
}  // namespace edgefly::mpc
