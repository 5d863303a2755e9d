// Controller: closed loop against the model (step, circle), delay compensation, safe plan, params, JSON.
#include "mpc_test_support.hpp"

#include <edgefly/mpc/controller.hpp>
#include <edgefly/mpc/riccati_solver.hpp>
#include <edgefly/mpc/solve_once.hpp>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <limits>

namespace edgefly::mpc {
namespace {

using test::Plant;

struct LoopStats {
  double max_x = -1e9, final_err = 0.0, rms = 0.0;
  int safe = 0;
};

/// Closed loop of `seconds` with delay 0: plant = the model, one plan step applied per control step.
LoopStats run_loop(const Params& p, Plant& plant, const std::function<ReferenceSample(double)>& ref_fn,
                   double seconds, double settle_s = 0.0) {
  Controller c(p);
  LoopStats st;
  const int steps = static_cast<int>(std::lround(seconds / p.dt_s));
  double se = 0.0;
  int n_se = 0;
  for (int i = 0; i < steps; ++i) {
    const auto ref = test::preview(ref_fn, plant.t_ns, p.dt_s, p.reference_preview_s);
    const Result& r = c.step(plant.odometry(), ref, plant.t_ns, 0.0);
    st.safe += r.status == Status::kSafePlan;
    plant.apply(r.plan[0], p.dt_s);
    const double t = ns_to_s(plant.t_ns);
    const double e = (plant.x.segment<3>(kPx) - ref_fn(t).p_W).norm();
    st.max_x = std::max(st.max_x, plant.x[kPx]);
    st.final_err = e;
    if (t >= settle_s) {
      se += e * e;
      ++n_se;
    }
  }
  st.rms = n_se ? std::sqrt(se / n_se) : 0.0;
  return st;
}

class MpcClosedLoop : public ::testing::TestWithParam<std::string> {};

TEST_P(MpcClosedLoop, OneMetreStepConvergesWithSmallOvershoot) {
  Params p;
  p.solver = GetParam();
  Plant plant(p);
  plant.x = test::hover_state({0, 0, 2});
  const LoopStats st = run_loop(p, plant, [](double) { return test::setpoint({1.0, 0.0, 2.0}); }, 6.0);
  EXPECT_EQ(st.safe, 0);
  EXPECT_LT(st.max_x, 1.10) << "overshoot beyond 10%";
  EXPECT_GT(st.max_x, 0.98);
  EXPECT_LT(st.final_err, 0.01);
  EXPECT_LT(std::abs(plant.x[kPz] - 2.0), 0.01);
}

TEST_P(MpcClosedLoop, CircleIsTrackedAgainstTheModel) {
  Params p;
  p.solver = GetParam();
  Plant plant(p);
  plant.x = test::hover_state(test::circle(0.0).p_W);
  plant.x.segment<3>(kVx) = test::circle(0.0).v_W;
  const LoopStats st = run_loop(p, plant, test::circle, GetParam() == "riccati" ? 20.0 : 5.0, 1.0);
  EXPECT_EQ(st.safe, 0);
  EXPECT_LT(st.rms, 0.05);
}

INSTANTIATE_TEST_SUITE_P(Mpc, MpcClosedLoop, ::testing::Values("riccati", "ceres"));

// In steady tracking the riccati solver mostly stops after one iteration, on a small KKT residual,
// without a confirming iteration. Every plan of such a closed loop must still be the optimum of its
// problem: first input within 1e-5 of the same problem solved from scratch to 1e-12.
TEST(MpcController, OneIterationExitsStillGiveTheOptimalPlan) {
  Params p;
  p.scheme = "sqp";  // the KKT exit of the sqp scheme (rti: test_schemes.cpp)
  Plant plant(p);
  plant.x = test::hover_state(test::circle(0.0).p_W);
  plant.x.segment<3>(kVx) = test::circle(0.0).v_W;
  Controller c(p);
  RiccatiSolver exact(p);
  exact.set_limits(200, 1e-12);
  int one_iteration = 0;
  const int steps = 300;
  for (int i = 0; i < steps; ++i) {
    const auto ref = test::preview(test::circle, plant.t_ns, p.dt_s, p.reference_preview_s);
    const Result& r = c.step(plant.odometry(), ref, plant.t_ns, 0.0);
    ASSERT_EQ(r.status, Status::kOk) << "step " << i;
    one_iteration += r.iterations == 1;
    exact.reset();
    ASSERT_TRUE(exact.solve(c.problem()).converged) << "step " << i;
    EXPECT_LT((c.solver().inputs()[0] - exact.inputs()[0]).cwiseAbs().maxCoeff(), 1e-5) << "step " << i;
    plant.apply(r.plan[0], p.dt_s);
  }
  EXPECT_GT(one_iteration, steps / 2) << "the one-iteration exit was rarely taken: this test would check little";
}

TEST(MpcController, FeedforwardReferencesFollowTheReferenceAcceleration) {
  Params p;
  p.feedforward = true;
  Plant plant(p);
  plant.x = test::hover_state(test::circle(0.0).p_W);
  plant.x.segment<3>(kVx) = test::circle(0.0).v_W;
  EXPECT_LT(run_loop(p, plant, test::circle, 10.0, 1.0).rms, 0.05);
  // The references of one step: thrust vector = a_ref + g e_z + drag, yaw 0.
  Controller c(p);
  Plant at_start(p);
  at_start.x = test::hover_state(test::circle(0.0).p_W);
  c.step(at_start.odometry(), test::preview(test::circle, 0, p.dt_s, p.reference_preview_s), 0, 0.0);
  const ReferenceSample r = test::circle(0.0);
  const Eigen::Vector3d t = r.a_W + Eigen::Vector3d(p.drag_coefficients_1ps[0] * r.v_W.x(),
                                                    p.drag_coefficients_1ps[1] * r.v_W.y(), kGravity_mps2);
  const InputVec& ud = c.problem().u_ref[0];
  EXPECT_NEAR(ud[kThrust], t.norm(), 1e-9);
  EXPECT_NEAR(ud[kPitchRef], std::atan2(t.x(), t.z()), 1e-9);
  EXPECT_NEAR(ud[kRollRef], std::atan2(-t.y(), std::hypot(t.x(), t.z())), 1e-9);
  EXPECT_NEAR(c.problem().x_ref[0][kPitch], ud[kPitchRef], 1e-12);
  EXPECT_LT(ud[kPitchRef], -0.01);  // centripetal acceleration towards -x at t = 0
}

TEST(MpcController, YawRateCommandInEveryStep) {
  Params p;
  Controller c(p);
  Plant plant(p);
  plant.x = test::hover_state({0, 0, 2});
  plant.yaw_rad = 0.2;
  const auto ref = test::preview([](double) { return test::setpoint({0, 0, 2}, 0.0); }, 0, p.dt_s, 2.0);
  const Result& r = c.step(plant.odometry(), ref, 0, 0.0);
  const double expected = std::clamp(p.yaw_gain_1ps * (0.0 - 0.2), -p.max_yaw_rate_rad_s, p.max_yaw_rate_rad_s);
  for (const PlanStep& s : r.plan) EXPECT_DOUBLE_EQ(s.yaw_rate_rad_s, expected);
}

TEST(MpcController, DelayCompensationPredictsWithTheInputsAlreadySent) {
  Params p;
  Controller c(p);
  Plant plant(p);
  plant.x = test::hover_state({0, 0, 2});
  const auto ref_fn = [](double) { return test::setpoint({1.0, -0.5, 2.5}); };
  // Step 1 at t = 0 (no delay): a plan P1 starting at 0.
  const Result& r1 = c.step(plant.odometry(), test::preview(ref_fn, 0, p.dt_s, 2.0), 0, 0.0);
  ASSERT_NE(r1.status, Status::kSafePlan);
  const std::vector<PlanStep> p1 = r1.plan;
  // Step 2: odometry sampled at 10 ms with a (different) state, delay 55 ms: P1 covers [10, 65) ms.
  OdometrySample odom = plant.odometry();
  odom.stamp_ns = s_to_ns(0.01);
  odom.v_W = {0.3, -0.2, 0.1};
  const double delay = 0.055;
  const Result& r2 = c.step(odom, test::preview(ref_fn, odom.stamp_ns, p.dt_s, 2.0), odom.stamp_ns, delay);
  EXPECT_NEAR(r2.delay_compensation_s, delay, 1e-12);
  EXPECT_EQ(r2.plan_start_ns, odom.stamp_ns + s_to_ns(delay));
  // Reference: integrate Eq. 1 with P1's steps 1..5 (10 ms each) and half of step 6.
  Model m = Model::from(p);
  StateVec x = StateVec::Zero();
  x.segment<3>(kPx) = odom.p_W;
  x.segment<3>(kVx) = odom.v_W;
  for (int j = 1; j <= 6; ++j) {
    const PlanStep& s = p1[static_cast<std::size_t>(j)];
    x = m.step(x, InputVec(s.thrust_mps2, s.roll_rad, s.pitch_rad), j == 6 ? 0.005 : 0.01);
  }
  EXPECT_LT((c.problem().x0 - x).cwiseAbs().maxCoeff(), 1e-12);
  // The prediction really moved the state (not a trivial pass-through).
  EXPECT_GT((c.problem().x0.segment<3>(kPx) - odom.p_W).norm(), 0.01);
  // u_{-1} of the rate cost is the sent input covering plan_start - dt (P1 step 5).
  EXPECT_DOUBLE_EQ(c.problem().u_prev[kThrust], p1[5].thrust_mps2);
}

TEST(MpcController, DelayCompensationCanBeSwitchedOff) {
  Params p;
  p.delay_compensation = false;
  Controller c(p);
  Plant plant(p);
  plant.x = test::hover_state({0, 0, 2});
  plant.x[kVx] = 1.0;
  const auto ref = test::preview([](double) { return test::setpoint({0, 0, 2}); }, 0, p.dt_s, 2.0);
  const Result& r = c.step(plant.odometry(), ref, 0, 0.1);
  EXPECT_EQ(r.delay_compensation_s, 0.0);
  EXPECT_EQ(r.plan_start_ns, 0);
  EXPECT_LT((c.problem().x0 - plant.x).cwiseAbs().maxCoeff(), 1e-12);
}

// The "no compensation" ablation (docs/results.md): with plans already in flight and a measured
// 55 ms delay, every step still solves from the measured state, and its plan starts at the
// odometry stamp (the relay's on_arrival playback then plays step 0 when it arrives).
TEST(MpcController, CompensationOffSolvesFromTheMeasuredStateWithPlansInFlight) {
  for (const bool compensation : {false, true}) {
    Params p;
    p.delay_compensation = compensation;
    Controller c(p);
    Plant plant(p);
    plant.x = test::hover_state({0, 0, 2});
    const auto ref_fn = [](double t) { return test::setpoint({1.0 + 0.1 * t, -0.5, 2.5}); };
    double max_shift = 0.0;
    for (int k = 0; k < 20; ++k) {
      const OdometrySample odom = plant.odometry();
      const Result& r = c.step(odom, test::preview(ref_fn, odom.stamp_ns, p.dt_s, 2.0), odom.stamp_ns, 0.055);
      ASSERT_NE(r.status, Status::kSafePlan);
      if (!compensation) {
        EXPECT_EQ(r.delay_compensation_s, 0.0) << k;
        EXPECT_EQ(r.plan_start_ns, odom.stamp_ns) << k;
        // Equal up to the quaternion round trip of the attitude (1e-12).
        EXPECT_LT((c.problem().x0 - plant.x).cwiseAbs().maxCoeff(), 1e-12) << "step " << k << ": not the measured state";
      }
      max_shift = std::max(max_shift, (c.problem().x0 - plant.x).cwiseAbs().maxCoeff());
      plant.apply(r.plan[0], p.dt_s);
    }
    // Positive control: with compensation the same loop solves from a predicted state.
    if (compensation) EXPECT_GT(max_shift, 1e-3);
    else EXPECT_LT(max_shift, 1e-12);
  }
}

void expect_safe_hover(const Result& r, const Params& p) {
  EXPECT_EQ(r.status, Status::kSafePlan);
  EXPECT_STRNE(r.safe_plan_reason, "");
  ASSERT_EQ(r.plan.size(), static_cast<std::size_t>(p.horizon_steps));
  for (const PlanStep& s : r.plan) {
    EXPECT_DOUBLE_EQ(s.thrust_mps2, kGravity_mps2 / p.thrust_scale);
    EXPECT_EQ(s.roll_rad, 0.0);
    EXPECT_EQ(s.pitch_rad, 0.0);
    EXPECT_EQ(s.yaw_rate_rad_s, 0.0);
  }
}

TEST(MpcController, SafePlanOnNonFiniteInputThenRecovers) {
  Params p;
  Controller c(p);
  Plant plant(p);
  plant.x = test::hover_state({0, 0, 2});
  const double nan = std::numeric_limits<double>::quiet_NaN();
  auto ref = test::preview([](double) { return test::setpoint({0.5, 0, 2}); }, 0, p.dt_s, 2.0);

  OdometrySample bad = plant.odometry();
  bad.v_W.x() = nan;
  expect_safe_hover(c.step(bad, ref, 0, 0.0), p);

  auto bad_ref = ref;
  bad_ref.samples[3].p_W.y() = std::numeric_limits<double>::infinity();
  expect_safe_hover(c.step(plant.odometry(), bad_ref, 0, 0.0), p);
  expect_safe_hover(c.step(plant.odometry(), ReferencePreview{}, 0, 0.0), p);

  // A reference that makes the cost overflow: the solver output is not finite -> safe plan.
  auto huge = test::preview([](double) { return test::setpoint({1e200, 0, 2}); }, 0, p.dt_s, 2.0);
  expect_safe_hover(c.step(plant.odometry(), huge, 0, 0.0), p);

  // Valid input again: a normal plan.
  plant.t_ns = s_to_ns(0.05);
  ref = test::preview([](double) { return test::setpoint({0.5, 0, 2}); }, plant.t_ns, p.dt_s, 2.0);
  const Result& ok = c.step(plant.odometry(), ref, plant.t_ns, 0.0);
  EXPECT_NE(ok.status, Status::kSafePlan);
  EXPECT_GT(ok.plan[0].pitch_rad, 0.0);  // heading towards x = 0.5
}

TEST(MpcController, ShortPreviewIsHeldAndReported) {
  Params p;
  Controller c(p);
  Plant plant(p);
  plant.x = test::hover_state({0, 0, 2});
  const auto ref = test::preview([](double) { return test::setpoint({0.2, 0, 2}); }, 0, p.dt_s, 0.5);
  const Result& r = c.step(plant.odometry(), ref, 0, 0.0);
  EXPECT_EQ(r.reference_steps_held, p.horizon_steps - 50);
  EXPECT_NE(r.status, Status::kSafePlan);
  EXPECT_DOUBLE_EQ(c.problem().x_ref.back()[kPx], 0.2);
}

TEST(MpcParams, DefaultsAreValid) { EXPECT_TRUE(validate(Params{}).empty()); }

TEST(MpcParams, ValidationRejectsBadValuesNamingTheKey) {
  const auto has = [](const std::vector<std::string>& errors, const std::string& key) {
    for (const auto& e : errors)
      if (e.rfind(key, 0) == 0) return true;
    return false;
  };
  Params p;
  p.horizon_steps = 0;
  p.weight_position = {1.0, 2.0};
  p.solver = "osqp";
  auto errors = validate(p);
  EXPECT_TRUE(has(errors, "horizon_steps")) << params::join(errors);
  EXPECT_TRUE(has(errors, "weights.position")) << params::join(errors);
  EXPECT_TRUE(has(errors, "solver")) << params::join(errors);

  Params q;
  q.thrust_min_mps2 = 15.0;
  q.thrust_max_mps2 = 12.0;
  errors = validate(q);
  EXPECT_TRUE(has(errors, "bounds.thrust_min_mps2")) << params::join(errors);

  Params r;
  r.horizon_steps = 200;  // 2 s + 0.3 s delay > 1.5 s preview
  errors = validate(r);
  ASSERT_EQ(errors.size(), 1u) << params::join(errors);
  EXPECT_TRUE(has(errors, "reference.preview_s")) << errors[0];

  Params s;
  s.max_tilt_rad = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(has(validate(s), "bounds.max_tilt_rad"));
  EXPECT_THROW(Controller{s}, params::ConfigError);
}

TEST(MpcSolveOnce, ReturnsTheFirstInputAsJson) {
  const std::string in = R"({
    "params": {"horizon_steps": 50, "solver": "riccati"},
    "state": {"p_W": [0, 0, 2], "v_W": [0, 0, 0], "roll_rad": 0, "pitch_rad": 0, "yaw_rad": 0},
    "reference": [{"t_s": 0, "p_W": [1, 0, 2]}]
  })";
  const auto out = nlohmann::json::parse(solve_once_json(in));
  EXPECT_EQ(out.at("status").get<int>(), 0) << out.dump();
  EXPECT_EQ(out.at("backend"), "riccati");
  EXPECT_GT(out.at("iterations").get<int>(), 0);
  EXPECT_GT(out.at("cost").get<double>(), 0.0);
  EXPECT_GT(out.at("first_input").at("pitch_rad").get<double>(), 0.05);  // towards +x
  EXPECT_NEAR(out.at("first_input").at("roll_rad").get<double>(), 0.0, 1e-9);

  try {
    solve_once_json(R"({"params": {"bounds.max_tilt_rad": 5}, "state": {}, "reference": [{}]})");
    FAIL() << "expected a ConfigError";
  } catch (const params::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("bounds.max_tilt_rad"), std::string::npos) << e.what();
  }
  EXPECT_THROW(solve_once_json("{not json"), std::invalid_argument);
}

}  // namespace
}  // namespace edgefly::mpc
