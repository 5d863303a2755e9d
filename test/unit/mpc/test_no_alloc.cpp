// The riccati solve and the controller step must not touch the heap: count operator new calls.
#include "mpc_test_support.hpp"

#include <edgefly/mpc/controller.hpp>
#include <edgefly/mpc/riccati_solver.hpp>

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

namespace {
std::atomic<long> g_allocations{0};
std::atomic<bool> g_counting{false};
}  // namespace

// Replaced global allocation functions (this test binary only).
void* operator new(std::size_t size) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) { return operator new(size); }
void* operator new(std::size_t size, std::align_val_t al) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
  const std::size_t a = static_cast<std::size_t>(al);
  if (void* p = std::aligned_alloc(a, (size + a - 1) / a * a)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size, std::align_val_t al) { return operator new(size, al); }
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"  // GCC cannot see that new uses malloc here
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop

namespace edgefly::mpc {
namespace {

TEST(MpcRiccatiNoAlloc, SolveDoesNotAllocate) {
  const Params p;
  RiccatiSolver solver(p);
  // Saturated problem first (exercises the active set), then warm-started shifts.
  ProblemData d = test::setpoint_problem(p, test::hover_state({0, 0, 2}), {3.0, -3.0, 4.0}, 0.3);
  g_allocations = 0;
  g_counting = true;
  const SolveStats st = solver.solve(d);
  for (int i = 0; i < 5; ++i) {
    d.x0 = solver.states()[1];
    d.u_prev = solver.inputs()[0];
    solver.shift(1);
    solver.solve(d);
  }
  g_counting = false;
  EXPECT_TRUE(st.usable);
  EXPECT_GT(st.qp_iterations, st.iterations);  // the active set did change
  EXPECT_EQ(g_allocations.load(), 0);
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
    g_allocations = 0;
    g_counting = true;
    const Result& r = c.step(plant.odometry(), ref, plant.t_ns, 0.02);
    g_counting = false;
    total += g_allocations.load();
    ASSERT_NE(r.status, Status::kSafePlan);
  }
  EXPECT_EQ(total, 0);
}

TEST(MpcRiccatiNoAlloc, RealTimeIterationDoesNotAllocate) {
  Params p;
  p.scheme = "rti";
  RiccatiSolver solver(p);
  ProblemData d = test::setpoint_problem(p, test::hover_state({0, 0, 2}), {3.0, -3.0, 4.0}, 0.3);
  g_allocations = 0;
  g_counting = true;
  const SolveStats cold = solver.solve(d);  // cold start: iterated to tolerance
  SolveStats warm;
  for (int i = 0; i < 5; ++i) {
    d.x0 = solver.states()[1];
    d.u_prev = solver.inputs()[0];
    solver.shift(1);
    warm = solver.solve(d);
  }
  g_counting = false;
  EXPECT_TRUE(cold.usable && cold.cold_start);
  EXPECT_TRUE(warm.usable && !warm.cold_start);
  EXPECT_EQ(warm.iterations, 1);
  EXPECT_EQ(g_allocations.load(), 0);
}

// Sanity check that the counter works at all (a test that cannot fail is a defect).
TEST(MpcRiccatiNoAlloc, CounterSeesAllocations) {
  g_allocations = 0;
  g_counting = true;
  auto* v = new std::vector<double>(100);
  g_counting = false;
  delete v;
  EXPECT_GE(g_allocations.load(), 1);
}

}  // namespace
}  // namespace edgefly::mpc
