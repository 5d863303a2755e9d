// The riccati solve and the controller step must not touch the heap: operator new calls and Eigen heap
// use counted by the shared allocation check (test/unit/support/alloc_check.hpp; mpc_core recompiled
// with EIGEN_RUNTIME_NO_MALLOC by edgefly_add_alloc_test).
#include "alloc_check.hpp"
#include "mpc_test_support.hpp"

#include <edgefly/mpc/controller.hpp>
#include <edgefly/mpc/riccati_solver.hpp>

#include <gtest/gtest.h>

#include <vector>

namespace edgefly::mpc {
namespace {

namespace alloc = ::edgefly::test;  // the shared allocation check (mpc's own test:: holds the plant)

TEST(MpcRiccatiNoAlloc, SolveDoesNotAllocate) {
  const Params p;
  RiccatiSolver solver(p);
  // Saturated problem first (exercises the active set), then warm-started shifts.
  ProblemData d = test::setpoint_problem(p, test::hover_state({0, 0, 2}), {3.0, -3.0, 4.0}, 0.3);
  SolveStats st;
  alloc::Allocations counted;
  {
    const alloc::AllocationScope scope;
    st = solver.solve(d);
    for (int i = 0; i < 5; ++i) {
      d.x0 = solver.states()[1];
      d.u_prev = solver.inputs()[0];
      solver.shift(1);
      solver.solve(d);
    }
    counted = scope.counted();
  }
  EXPECT_TRUE(st.usable);
  EXPECT_GT(st.qp_iterations, st.iterations);  // the active set did change
  EXPECT_EQ(counted.operator_new, 0);
  EXPECT_EQ(counted.eigen, 0);
}

TEST(MpcRiccatiNoAlloc, ControllerStepDoesNotAllocate) {
  const Params p;
  Controller c(p);
  test::Plant plant(p);
  plant.x = test::hover_state({2.0, 0, 2});
  const auto ref_at = [&](TimeNs t) { return test::preview(test::circle, t, p.dt_s, p.reference_preview_s); };
  auto ref = ref_at(0);
  c.step(plant.odometry(), ref, 0, 0.02);  // first call: nothing to count yet
  long total = 0;
  for (int i = 0; i < 20; ++i) {
    plant.apply(c.step(plant.odometry(), ref, plant.t_ns, 0.02).plan[0], p.dt_s);
    ref = ref_at(plant.t_ns);  // built outside the counted region
    Status status;
    {
      const alloc::AllocationScope scope;
      status = c.step(plant.odometry(), ref, plant.t_ns, 0.02).status;
      total += scope.counted().total();
    }
    ASSERT_NE(status, Status::kSafePlan);
  }
  EXPECT_EQ(total, 0);
}

TEST(MpcRiccatiNoAlloc, RealTimeIterationDoesNotAllocate) {
  Params p;
  p.scheme = "rti";
  RiccatiSolver solver(p);
  ProblemData d = test::setpoint_problem(p, test::hover_state({0, 0, 2}), {3.0, -3.0, 4.0}, 0.3);
  SolveStats cold, warm;
  alloc::Allocations counted;
  {
    const alloc::AllocationScope scope;
    cold = solver.solve(d);  // cold start: iterated to tolerance
    for (int i = 0; i < 5; ++i) {
      d.x0 = solver.states()[1];
      d.u_prev = solver.inputs()[0];
      solver.shift(1);
      warm = solver.solve(d);
    }
    counted = scope.counted();
  }
  EXPECT_TRUE(cold.usable && cold.cold_start);
  EXPECT_TRUE(warm.usable && !warm.cold_start);
  EXPECT_EQ(warm.iterations, 1);
  EXPECT_EQ(counted.operator_new, 0);
  EXPECT_EQ(counted.eigen, 0);
}

// Sanity check that the counter works at all (a test that cannot fail is a defect).
TEST(MpcRiccatiNoAlloc, CounterSeesAllocations) {
  long seen = 0;
  {
    const alloc::AllocationScope scope;
    auto* v = new std::vector<double>(100);
    seen = scope.counted().operator_new;
    delete v;
  }
  EXPECT_GE(seen, 1);
}

}  // namespace
}  // namespace edgefly::mpc
