// Both backends on single problems: hover fixed point, bounds, agreement, convergence to KKT points.
#include "mpc_test_support.hpp"

#include <edgefly/mpc/ceres_solver.hpp>
#include <edgefly/mpc/riccati_solver.hpp>

#include <gtest/gtest.h>

namespace edgefly::mpc {
namespace {

using test::hover_state;
using test::setpoint_problem;

Params with_solver(const std::string& s) {
  Params p;
  p.solver = s;
  return p;
}

double max_first_input_diff(const Solver& a, const Solver& b) {
  return (a.inputs()[0] - b.inputs()[0]).cwiseAbs().maxCoeff();
}

class MpcBackends : public ::testing::TestWithParam<std::string> {};

TEST_P(MpcBackends, HoverIsAFixedPoint) {
  const Params p = with_solver(GetParam());
  const ProblemData d = setpoint_problem(p, hover_state({1, 2, 3}), {1, 2, 3});
  auto solver = make_solver(p);
  const SolveStats st = solver->solve(d);
  ASSERT_TRUE(st.usable);
  EXPECT_LT(st.cost, 1e-12);
  for (const InputVec& u : solver->inputs()) EXPECT_LT((u - d.hover_input()).cwiseAbs().maxCoeff(), 1e-9);
  // A second solve from the converged warm start changes nothing.
  solver->shift(1);
  const SolveStats st2 = solver->solve(d);
  EXPECT_TRUE(st2.converged);
  for (const InputVec& u : solver->inputs()) EXPECT_LT((u - d.hover_input()).cwiseAbs().maxCoeff(), 1e-9);
}

TEST_P(MpcBackends, BoundsAreNeverViolatedOnSaturatedProblems) {
  const Params p = with_solver(GetParam());
  std::mt19937 gen(7);
  std::uniform_real_distribution<double> far(-6.0, 6.0), vel(-4.0, 4.0), ang(-0.5, 0.5);
  auto solver = make_solver(p);
  RiccatiSolver exact(Params{});  // decides whether the problem's optimum is saturated
  int saturated = 0;
  for (int trial = 0; trial < 20; ++trial) {
    StateVec x0 = hover_state({0, 0, 2});
    for (int i = 0; i < 3; ++i) x0[kVx + i] = vel(gen);
    x0[kRoll] = ang(gen);
    x0[kPitch] = ang(gen);
    const ProblemData d = setpoint_problem(p, x0, {far(gen), far(gen), 2.0 + far(gen)}, ang(gen) * 6);
    solver->reset();
    const SolveStats st = solver->solve(d);
    ASSERT_TRUE(st.usable) << "trial " << trial;
    for (const InputVec& u : solver->inputs()) {
      ASSERT_TRUE(u.allFinite());
      for (int i = 0; i < kNu; ++i) {
        EXPECT_GE(u[i], d.u_min[i]) << "trial " << trial;
        EXPECT_LE(u[i], d.u_max[i]) << "trial " << trial;
      }
    }
    exact.reset();
    exact.solve(d);
    bool any_at_bound = false;
    for (const InputVec& u : exact.inputs())
      any_at_bound = any_at_bound || ((u - d.u_min).array() < 1e-6).any() || ((d.u_max - u).array() < 1e-6).any();
    saturated += any_at_bound ? 1 : 0;
  }
  EXPECT_GE(saturated, 15);  // the problems really are saturated
}

INSTANTIATE_TEST_SUITE_P(Mpc, MpcBackends, ::testing::Values("riccati", "ceres"));

TEST(MpcRiccati, MatchesAFullyConvergedSolveAndIsKktOnSaturatedProblems) {
  const Params p;
  std::mt19937 gen(11);
  std::uniform_real_distribution<double> far(-5.0, 5.0), vel(-3.0, 3.0);
  RiccatiSolver fast(p), exact(p);
  exact.set_limits(200, 1e-12);
  for (int trial = 0; trial < 10; ++trial) {
    StateVec x0 = hover_state({0, 0, 2});
    for (int i = 0; i < 3; ++i) x0[kVx + i] = vel(gen);
    const ProblemData d = setpoint_problem(p, x0, {far(gen), far(gen), 2.0 + far(gen)});
    fast.reset();
    exact.reset();
    const SolveStats sf = fast.solve(d);
    const SolveStats se = exact.solve(d);
    ASSERT_TRUE(sf.usable && se.usable);
    EXPECT_TRUE(se.converged) << "trial " << trial;
    EXPECT_LT(max_first_input_diff(fast, exact), 1e-3) << "trial " << trial;
    // KKT of the box-constrained problem: projected gradient ~ 0 (relative to the gradient scale).
    EXPECT_LT(projected_gradient_norm(d, exact.inputs()), 1e-6) << "trial " << trial;
    EXPECT_LT(se.max_defect, 1e-10);
    int active = 0;
    for (int k = 0; k < p.horizon_steps; ++k)
      for (int i = 0; i < kNu; ++i) active += exact.active(k, i) != 0;
    EXPECT_GT(active, 0) << "trial " << trial << " is not saturated";
  }
}

TEST(MpcBackendsAgree, FirstInputOnUnsaturatedProblems) {
  Params pr, pc;
  pc.solver = "ceres";
  std::mt19937 gen(3);
  std::uniform_real_distribution<double> off(-0.3, 0.3), vel(-0.3, 0.3);
  RiccatiSolver riccati(pr);
  CeresSolver ceres_solver(pc);
  int compared = 0;
  for (int trial = 0; trial < 12; ++trial) {
    StateVec x0 = hover_state({0, 0, 2});
    for (int i = 0; i < 3; ++i) x0[kVx + i] = vel(gen);
    const ProblemData d = setpoint_problem(pr, x0, {off(gen), off(gen), 2.0 + off(gen)}, off(gen) * 10);
    riccati.reset();
    ceres_solver.reset();
    const SolveStats sr = riccati.solve(d);
    ASSERT_TRUE(sr.usable);
    bool saturated = false;
    for (const InputVec& u : riccati.inputs())
      saturated = saturated || ((u - d.u_min).array() < 1e-3).any() || ((d.u_max - u).array() < 1e-3).any();
    if (saturated) continue;  // the saturated case is covered below (Ceres' bound handling is inexact)
    ++compared;
    const SolveStats sc = ceres_solver.solve(d);
    ASSERT_TRUE(sc.usable);
    EXPECT_TRUE(sc.converged) << "trial " << trial;
    EXPECT_LT(max_first_input_diff(riccati, ceres_solver), 1e-3) << "trial " << trial;
    EXPECT_NEAR(sr.cost, sc.cost, 1e-4 * (1.0 + sr.cost)) << "trial " << trial;
  }
  EXPECT_GE(compared, 6);
}

TEST(MpcBackendsAgree, CeresIsFeasibleButNotOptimalOnSaturatedProblems) {
  // Documents the quality of Ceres' bound handling (projected steps): within bounds, never better
  // than the exact box-constrained optimum.
  Params pr, pc;
  pc.solver = "ceres";
  RiccatiSolver riccati(pr);
  CeresSolver ceres_solver(pc);
  const ProblemData d = setpoint_problem(pr, hover_state({0, 0, 2}), {3.0, -2.0, 3.0});
  const SolveStats sr = riccati.solve(d);
  const SolveStats sc = ceres_solver.solve(d);
  ASSERT_TRUE(sr.usable && sc.usable && sr.converged);
  EXPECT_GE(sc.cost, sr.cost * (1.0 - 1e-6));
  for (const InputVec& u : ceres_solver.inputs())
    EXPECT_TRUE(((u - d.u_min).array() >= 0.0).all() && ((d.u_max - u).array() >= 0.0).all());
}

TEST(MpcRiccati, ShiftedWarmStartConvergesInFewIterations) {
  Params p;
  p.scheme = "sqp";  // warm starts iterated to tolerance (rti takes one iteration: test_schemes.cpp)
  RiccatiSolver s(p);
  ProblemData d = setpoint_problem(p, hover_state({0, 0, 2}), {0.5, 0.0, 2.0});
  const SolveStats first = s.solve(d);
  ASSERT_TRUE(first.converged);
  // Next problem: the state the plan predicts one step later; the shifted solution is near-optimal.
  d.x0 = s.states()[1];
  d.u_prev = s.inputs()[0];
  s.shift(1);
  const SolveStats next = s.solve(d);
  EXPECT_TRUE(next.converged);
  EXPECT_LE(next.iterations, 3);
  // A warm-started solve may stop on a small KKT residual without a confirming iteration: its plan
  // must still be the optimum (first input within 1e-5 of a solve converged to 1e-12).
  RiccatiSolver exact(p);
  exact.set_limits(200, 1e-12);
  ASSERT_TRUE(exact.solve(d).converged);
  EXPECT_LT(max_first_input_diff(s, exact), 1e-5);
}

TEST(MpcCeres, GradientToleranceStopSavesTheConfirmingLinearSolve) {
  // With ceres_gradient_tolerance LM ends after an accepted step whose projected gradient is small,
  // instead of on the function tolerance, which Ceres tests on the next step (one more linear solve)
  // and then discards that step. Same closed loop (both warm-started by shifting their own solution):
  // the plans must be those of the strict setting (1e-12) while settling on a setpoint.
  const Params p;
  CeresSolver fast(p), strict(p);
  strict.set_limits(p.max_iterations, p.ceres_outer_iterations, p.ceres_defect_tolerance, 1e-12);
  ProblemData d = setpoint_problem(p, hover_state({0, 0, 2}), {0.3, -0.2, 2.1});
  ASSERT_TRUE(fast.solve(d).usable);
  ASSERT_TRUE(strict.solve(d).usable);
  int fast_solves = 0, strict_solves = 0;
  for (int step = 0; step < 100; ++step) {
    d.x0 = fast.states()[1];
    d.u_prev = fast.inputs()[0];
    fast.shift(1);
    strict.shift(1);
    const SolveStats sf = fast.solve(d);
    const SolveStats ss = strict.solve(d);
    ASSERT_TRUE(sf.converged && ss.converged) << "step " << step;
    EXPECT_LT(max_first_input_diff(fast, strict), 1e-9) << "step " << step;
    EXPECT_LT(sf.max_defect, p.ceres_defect_tolerance) << "step " << step;
    EXPECT_LE(fast.linear_solves(), strict.linear_solves()) << "step " << step;
    fast_solves += fast.linear_solves();
    strict_solves += strict.linear_solves();
  }
  EXPECT_LT(fast_solves, strict_solves);  // once settled, 2 linear solves per step instead of 3
}

}  // namespace
}  // namespace edgefly::mpc
