// Trajectories against their analytic values, the ramp-in, yaw modes and the preview.
#include "edgefly/reference_generator/trajectory.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace edgefly::reference {
namespace {

constexpr double kPi = 3.14159265358979323846;

Params no_ramp(const std::string& type) {
  Params p;
  p.type = type;
  p.ramp.duration_s = 0.0;
  return p;
}

void expect_vec(const Eigen::Vector3d& got, const Eigen::Vector3d& want, double tol, const std::string& what) {
  EXPECT_LT((got - want).norm(), tol) << what << ": got " << got.transpose() << ", want " << want.transpose();
}

TEST(ReferenceGeneratorTrajectory, CircleMatchesAnalyticValues) {
  const Trajectory tr = Trajectory::from_params(no_ramp("circle"));
  const double w = 2 * kPi / 20.0, R = 2.0;
  // t = 0: on +x; t = 5 s: a quarter turn, on +y.
  expect_vec(tr.sample(0.0).p_W, {2, 0, 2}, 1e-12, "p(0)");
  expect_vec(tr.sample(0.0).v_W, {0, R * w, 0}, 1e-12, "v(0)");
  expect_vec(tr.sample(0.0).a_W, {-R * w * w, 0, 0}, 1e-12, "a(0)");
  expect_vec(tr.sample(5.0).p_W, {0, 2, 2}, 1e-12, "p(5)");
  expect_vec(tr.sample(5.0).v_W, {-R * w, 0, 0}, 1e-12, "v(5)");
  for (double t : {1.3, 7.7, 12.0, 19.9}) {
    const ReferenceSample s = tr.sample(t);
    EXPECT_NEAR(s.v_W.norm(), R * w, 1e-12) << "speed 0.628 m/s at t=" << t;
    EXPECT_NEAR(s.a_W.norm(), R * w * w, 1e-12) << "centripetal 0.197 m/s^2 at t=" << t;
    EXPECT_NEAR((s.p_W.head<2>()).norm(), R, 1e-12);
    EXPECT_NEAR(s.v_W.head<2>().dot(s.p_W.head<2>()), 0.0, 1e-12);
  }
  EXPECT_TRUE(std::isinf(tr.duration_s()));
}

// A fleet flies phase-shifted copies: the same curve, started phase_rad further on.
TEST(ReferenceGeneratorTrajectory, PhaseShiftsCircleHelixAndFigureEight) {
  for (const std::string type : {"circle", "helix", "figure8"}) {
    Params p = no_ramp(type);
    const Trajectory base = Trajectory::from_params(p);
    p.phase_rad = kPi / 2;
    const Trajectory shifted = Trajectory::from_params(p);
    const double quarter_s = 20.0 / 4;  // every default period is 20 s
    for (double t : {0.0, 3.3, 11.0}) {
      Eigen::Vector3d want = base.sample(t + quarter_s).p_W;
      if (type == "helix") want.z() = base.sample(t).p_W.z();  // the climb is in time, not in phase
      expect_vec(shifted.sample(t).p_W, want, 1e-9, type + " p(" + std::to_string(t) + ")");
      Eigen::Vector3d v_want = base.sample(t + quarter_s).v_W;
      v_want.z() = base.sample(t).v_W.z();
      expect_vec(shifted.sample(t).v_W, v_want, 1e-9, type + " v(" + std::to_string(t) + ")");
    }
  }
  EXPECT_NEAR(Trajectory::from_params([] { Params p = no_ramp("circle"); p.phase_rad = kPi; return p; }()).sample(0.0).p_W.x(),
              -2.0, 1e-12) << "phase pi starts on -x";
}

TEST(ReferenceGeneratorTrajectory, HelixClimbsOneToFiveMetresOverEightySeconds) {
  const Trajectory tr = Trajectory::from_params(no_ramp("helix"));
  const ReferenceSample s0 = tr.sample(0.0), s40 = tr.sample(40.0), s80 = tr.sample(80.0), s90 = tr.sample(90.0);
  EXPECT_NEAR(s0.p_W.z(), 1.0, 1e-12);
  EXPECT_NEAR(s40.p_W.z(), 3.0, 1e-12);
  EXPECT_NEAR(s40.v_W.z(), 4.0 / 80.0, 1e-12);
  EXPECT_NEAR(s80.p_W.z(), 5.0, 1e-12);
  EXPECT_NEAR(s90.p_W.z(), 5.0, 1e-12);
  EXPECT_NEAR(s90.v_W.z(), 0.0, 1e-12);
  // 40 s = two revolutions: back on +x.
  EXPECT_NEAR(s40.p_W.x(), 2.0, 1e-9);
  EXPECT_NEAR(s40.p_W.y(), 0.0, 1e-9);
  const double w = 2 * kPi / 20.0;
  EXPECT_NEAR(s40.v_W.norm(), std::hypot(2.0 * w, 0.05), 1e-12);
  EXPECT_NEAR(s40.a_W.norm(), 2.0 * w * w, 1e-12);
}

TEST(ReferenceGeneratorTrajectory, FigureEightMatchesAnalyticValues) {
  const Trajectory tr = Trajectory::from_params(no_ramp("figure8"));
  const double w = 2 * kPi / 20.0;
  expect_vec(tr.sample(0.0).p_W, {0, 0, 2}, 1e-12, "p(0)");
  expect_vec(tr.sample(0.0).v_W, {2 * w, 2 * 1 * w, 0}, 1e-12, "v(0)");
  expect_vec(tr.sample(5.0).p_W, {2, 0, 2}, 1e-12, "p(5): x extreme, y back at 0");
  expect_vec(tr.sample(5.0).a_W, {-2 * w * w, 0, 0}, 1e-12, "a(5)");
  expect_vec(tr.sample(2.5).p_W, {2 * std::sin(w * 2.5), 1.0, 2}, 1e-12, "p(2.5): y extreme");
}

TEST(ReferenceGeneratorTrajectory, HoverAndStep) {
  Params p = no_ramp("step");
  p.step.time_s = 3.0;
  const Trajectory tr = Trajectory::from_params(p);
  expect_vec(tr.sample(2.99).p_W, {0, 0, 2}, 1e-12, "before the step");
  expect_vec(tr.sample(3.0).p_W, {1, 0, 2}, 1e-12, "after the step");
  EXPECT_EQ(tr.sample(3.0).v_W.norm(), 0.0);
  const Trajectory hover = Trajectory::from_params(no_ramp("hover"));
  expect_vec(hover.sample(42.0).p_W, {0, 0, 2}, 1e-12, "hover");
}

TEST(ReferenceGeneratorTrajectory, RampInStartsAtRestAtTheStartPointAndJoinsC2) {
  Params p;  // circle, ramp 5 s from (0, 0, 1)
  p.start.p_m = {0.5, -0.5, 0.8};
  p.start.yaw_rad = 0.3;
  p.yaw.mode = "tangent";
  const Trajectory tr = Trajectory::from_params(p);
  const Trajectory base = Trajectory::from_params(no_ramp("circle"));
  const ReferenceSample s0 = tr.sample(0.0);
  expect_vec(s0.p_W, {0.5, -0.5, 0.8}, 1e-12, "start point");
  EXPECT_LT(s0.v_W.norm(), 1e-12);
  EXPECT_LT(s0.a_W.norm(), 1e-12);
  EXPECT_NEAR(s0.yaw_rad, 0.3, 1e-12);
  EXPECT_NEAR(s0.yaw_rate_rad_s, 0.0, 1e-12);
  expect_vec(tr.sample(-1.0).p_W, s0.p_W, 1e-12, "before start: held");
  // At and after the ramp the reference is the base trajectory itself.
  for (double t : {5.0, 6.0, 13.0}) {
    expect_vec(tr.sample(t).p_W, base.sample(t).p_W, 1e-12, "after the ramp");
    EXPECT_NEAR(tr.sample(t).yaw_rad, std::atan2(base.sample(t).v_W.y(), base.sample(t).v_W.x()), 1e-12);
  }
  // Continuity of p, v, a (and yaw, yaw rate) across the joint at 5 s, and smoothness inside the ramp.
  const double eps = 1e-7;
  const ReferenceSample l = tr.sample(5.0 - eps), r = tr.sample(5.0 + eps);
  expect_vec(l.p_W, r.p_W, 1e-6, "p at the joint");
  expect_vec(l.v_W, r.v_W, 1e-6, "v at the joint");
  expect_vec(l.a_W, r.a_W, 1e-5, "a at the joint");
  EXPECT_NEAR(wrap_pi(l.yaw_rad - r.yaw_rad), 0.0, 1e-6);
  EXPECT_NEAR(l.yaw_rate_rad_s, r.yaw_rate_rad_s, 1e-5);
  const double h = 1e-3;
  for (double t = h; t < 5.0 - h; t += 0.37) {
    const ReferenceSample a = tr.sample(t - h), b = tr.sample(t + h), c = tr.sample(t);
    expect_vec((b.p_W - a.p_W) / (2 * h), c.v_W, 1e-5, "v = dp/dt in the ramp");
    expect_vec((b.v_W - a.v_W) / (2 * h), c.a_W, 1e-5, "a = dv/dt in the ramp");
  }
}

TEST(ReferenceGeneratorTrajectory, TangentYawFollowsTheCircle) {
  Params p = no_ramp("circle");
  p.yaw.mode = "tangent";
  const Trajectory tr = Trajectory::from_params(p);
  const double w = 2 * kPi / 20.0;
  for (double t : {0.0, 3.0, 11.0}) {
    const ReferenceSample s = tr.sample(t);
    EXPECT_NEAR(wrap_pi(s.yaw_rad - (w * t + kPi / 2)), 0.0, 1e-12);
    EXPECT_NEAR(s.yaw_rate_rad_s, w, 1e-12);
  }
}

TEST(ReferenceGeneratorTrajectory, PreviewCoversTheHorizonOnAbsoluteTimes) {
  Params p;
  const Trajectory tr = Trajectory::from_params(p);
  const TimeNs start = 1'000'000'000'000, stamp = start + 7'500'000'000;
  ReferencePreview preview;
  fill_preview(tr, start, stamp, p.preview.dt_s, preview_count(p), preview);
  ASSERT_EQ(preview.samples.size(), 151u);  // 1.5 s at 10 ms, both ends: covers N*dt = 100 * 0.01 s
  EXPECT_EQ(preview.stamp_ns, stamp);
  EXPECT_EQ(preview.samples.front().t_ns, stamp);
  EXPECT_EQ(preview.samples.back().t_ns, stamp + 1'500'000'000);
  for (std::size_t k : {0u, 37u, 150u}) {
    const ReferenceSample want = tr.sample(7.5 + 0.01 * static_cast<double>(k));
    expect_vec(preview.samples[k].p_W, want.p_W, 1e-9, "preview sample");
    expect_vec(preview.samples[k].v_W, want.v_W, 1e-9, "preview sample");
  }
  const double horizon_s = ns_to_s(preview.samples.back().t_ns - preview.samples.front().t_ns);
  EXPECT_GE(horizon_s, 100 * 0.01);
}

TEST(ReferenceGeneratorTrajectory, UnknownTypeNamesTheKey) {
  Params p;
  p.type = "spiral";
  try {
    Trajectory::from_params(p);
    FAIL() << "expected a throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("type=spiral"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace edgefly::reference
