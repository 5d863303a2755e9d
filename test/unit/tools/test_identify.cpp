// edgefly-identify core: CSV parsing and errors, alignment, the residual against the MPC model,
// parameter recovery on synthetic flights (within 5%), the written MPC config, and closed-loop
// tracking of the MPC with identified vs default parameters.
#include "identify_test_support.hpp"

#include <edgefly/identify/identify.hpp>
#include <edgefly/identify/mpc_config.hpp>
#include <edgefly/identify/recording.hpp>
#include <edgefly/mpc/controller.hpp>

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <functional>
#include <random>
#include <string>
#include <unistd.h>

namespace edgefly::identify {
namespace {

using mpc::InputVec;
using mpc::StateVec;

void expect_throw_containing(const std::function<void()>& f, const std::vector<std::string>& parts) {
  try {
    f();
    ADD_FAILURE() << "no exception";
  } catch (const InputError& e) {
    for (const auto& p : parts) EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << e.what() << " lacks " << p;
  }
}

void print_fit(const char* what, const ParamVec& truth, const FitResult& r) {
  std::printf("%s\n  %-24s %9s %9s %9s %7s\n", what, "parameter", "true", "initial", "estimate", "err%");
  for (int i = 0; i < kNp; ++i) {
    const auto u = static_cast<std::size_t>(i);
    std::printf("  %-24s %9.4f %9.4f %9.4f %7.3f\n", kParamNames[u], truth[u], r.initial[u], r.estimate[u],
                100.0 * (r.estimate[u] - truth[u]) / truth[u]);
  }
}

void expect_within(const ParamVec& truth, const ParamVec& est, double rel) {
  for (int i = 0; i < kNp; ++i) {
    const auto u = static_cast<std::size_t>(i);
    EXPECT_NEAR(est[u], truth[u], rel * std::abs(truth[u])) << kParamNames[u];
  }
}

std::string temp_dir(const std::string& tag) {
  const auto d = std::filesystem::temp_directory_path() / ("edgefly-identify-" + tag + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d.string();
}

// ---- CSV ----------------------------------------------------------------------------------------

TEST(ToolsIdentifyCsv, ParsesTheRecorderColumnsInAnyOrderAndDividesThrustByMass) {
  const auto odom = parse_odometry_csv(
      "t_s,stamp_ns,x_m,y_m,z_m,vx_mps,vy_mps,vz_mps,roll_rad,pitch_rad,yaw_rad\n"
      "0.5,500000000,1,2,3,0.1,0.2,0.3,0.01,-0.02,1.5\n",
      "odometry.csv");
  ASSERT_EQ(odom.size(), 1u);
  EXPECT_EQ(odom[0].p_W[2], 3.0);
  EXPECT_EQ(odom[0].v_W[1], 0.2);
  EXPECT_EQ(odom[0].pitch_rad, -0.02);
  EXPECT_EQ(odom[0].yaw_rad, 1.5);
  const auto cmd = parse_command_csv("thrust_n,t_s,pitch_rad,roll_rad,yaw_rate_rad_s\n15,0.25,0.2,0.1,0\n",
                                     "attitude_command.csv", 1.5);
  ASSERT_EQ(cmd.size(), 1u);
  EXPECT_DOUBLE_EQ(cmd[0].thrust_mps2, 10.0);
  EXPECT_EQ(cmd[0].roll_rad, 0.1);
  EXPECT_EQ(cmd[0].pitch_rad, 0.2);
}

TEST(ToolsIdentifyCsv, ErrorsNameFileRowAndColumn) {
  const std::string header = "t_s,roll_rad,pitch_rad,yaw_rate_rad_s,thrust_n\n";
  expect_throw_containing([&] { parse_command_csv("t_s,roll_rad,pitch_rad,thrust_n\n0,0,0,0\n", "a.csv", 1.5); },
                          {"a.csv", "missing column 'yaw_rate_rad_s'"});
  expect_throw_containing([&] { parse_command_csv(header + "0,0,0,0,14\n0.01,0,zero,0,14\n", "b.csv", 1.5); },
                          {"b.csv", "row 2", "line 3", "'pitch_rad'", "'zero'"});
  expect_throw_containing([&] { parse_command_csv(header + "0,0,0\n", "c.csv", 1.5); }, {"c.csv", "row 1", "3 cells"});
  expect_throw_containing([&] { parse_command_csv(header, "d.csv", 1.5); }, {"d.csv", "no data rows"});
  expect_throw_containing([&] { parse_odometry_csv("", "e.csv"); }, {"e.csv", "empty file"});
  expect_throw_containing([&] { load_run("/nonexistent/run", 1.5); }, {"/nonexistent/run", "not a directory"});
}

TEST(ToolsIdentifyCsv, WriteThenLoadRoundTripsAndSortsByTime) {
  Recording rec;
  for (int k = 0; k < 3; ++k) {
    OdometryRow o;
    o.t_s = 0.01 * (2 - k);  // reversed on purpose
    o.v_W[0] = k;
    rec.odometry.push_back(o);
    CommandRow c;
    c.t_s = 0.01 * k;
    c.thrust_mps2 = 9.0 + k;
    rec.commands.push_back(c);
  }
  const std::string dir = temp_dir("roundtrip");
  write_run(dir, rec, 2.0);
  const Recording back = load_run(dir, 2.0);
  ASSERT_EQ(back.odometry.size(), 3u);
  EXPECT_EQ(back.odometry_reordered, 2);
  EXPECT_EQ(back.odometry[0].v_W[0], 2.0);  // t = 0 was written last
  EXPECT_DOUBLE_EQ(back.commands[2].thrust_mps2, 11.0);
  std::filesystem::remove_all(dir);
}

// ---- alignment ----------------------------------------------------------------------------------

Recording three_samples() {
  Recording rec;
  for (int k = 0; k < 3; ++k) {
    OdometryRow o;
    o.t_s = 0.01 * k;
    o.p_W[2] = 2.0;
    rec.odometry.push_back(o);
  }
  CommandRow c1, c2;
  c1.t_s = 0.0;
  c1.thrust_mps2 = 8.0;
  c1.roll_rad = 0.1;
  c2.t_s = 0.015;
  c2.thrust_mps2 = 12.0;
  c2.roll_rad = 0.3;
  rec.commands = {c1, c2};
  return rec;
}

TEST(ToolsIdentifyAlign, CommandsAreAveragedOverEachSubstepWithTheDelay) {
  AlignOptions opt;
  AlignedFlight f = align(three_samples(), opt);
  ASSERT_EQ(f.intervals.size(), 2u);
  EXPECT_EQ(f.valid_intervals, 2);
  const Substep& s0 = f.substeps[static_cast<std::size_t>(f.intervals[0].first_substep)];
  const Substep& s1 = f.substeps[static_cast<std::size_t>(f.intervals[1].first_substep)];
  EXPECT_NEAR(s0.thrust_mps2, 8.0, 1e-12);
  EXPECT_NEAR(s1.thrust_mps2, 10.0, 1e-9);  // half of [0.01, 0.02) at 8, half at 12
  EXPECT_NEAR(s1.roll_ref_rad, 0.2, 1e-9);
  EXPECT_NEAR(s1.h_s, 0.01, 1e-15);

  opt.command_delay_s = 0.005;  // the second command now acts from 0.02: not in interval 1
  f = align(three_samples(), opt);
  EXPECT_NEAR(f.substeps[static_cast<std::size_t>(f.intervals[1].first_substep)].thrust_mps2, 8.0, 1e-9);

  opt = AlignOptions{};
  opt.integration_step_s = 0.001;  // 10 substeps of 1 ms: the switch at 15 ms is resolved exactly
  f = align(three_samples(), opt);
  ASSERT_EQ(f.intervals[1].substeps, 10);
  EXPECT_NEAR(f.substeps[static_cast<std::size_t>(f.intervals[1].first_substep + 4)].thrust_mps2, 8.0, 1e-9);
  EXPECT_NEAR(f.substeps[static_cast<std::size_t>(f.intervals[1].first_substep + 5)].thrust_mps2, 12.0, 1e-9);
}

TEST(ToolsIdentifyAlign, UnusableIntervalsAreDroppedAndCountedByReason) {
  Recording rec;
  const double z[] = {2, 2, 0.1, 2, 2, 2, 2, 2, 2};
  const double t[] = {0, 0.01, 0.02, 0.03, 0.04, 0.20, 0.21, 0.22, 0.23};
  for (int k = 0; k < 9; ++k) {
    OdometryRow o;
    o.t_s = t[k];
    o.p_W[2] = z[k];
    if (k == 7) o.v_W[1] = std::nan("");
    rec.odometry.push_back(o);
  }
  CommandRow c;
  c.t_s = 0.005;
  c.thrust_mps2 = 9.8;
  rec.commands = {c};
  c.t_s = 0.031;
  c.thrust_mps2 = 0.0;  // motors idle from 0.031
  rec.commands.push_back(c);
  const AlignedFlight f = align(rec, AlignOptions{});
  // 0-1: no command yet; 1-2, 2-3: low altitude; 3-4: low thrust (90% idle: mean 0.98); 4-5: gap 0.16 s;
  // 5-6: low thrust; 6-7, 7-8: non-finite.
  EXPECT_EQ(f.dropped.no_command, 1);
  EXPECT_EQ(f.dropped.low_altitude, 2);
  EXPECT_EQ(f.dropped.gap, 1);
  EXPECT_EQ(f.dropped.non_finite, 2);
  EXPECT_EQ(f.dropped.low_thrust, 2);
  EXPECT_EQ(f.valid_intervals, 0);
  Params p;
  expect_throw_containing([&] { fit(f, p, to_vector(mpc::Params{})); },
                          {"no window of 10", "0 of 8 intervals valid", "2 below min altitude"});
}

// ---- the residual is the MPC's model ------------------------------------------------------------

TEST(ToolsIdentifyResidual, OneStepPredictionEqualsTheMpcModelStep) {
  const mpc::Params truth = test::true_params();
  mpc::Model model = mpc::Model::from(truth);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    StateVec x = StateVec::Zero();
    for (int i = 3; i < 8; ++i) x[i] = (i < 6 ? 1.5 : 0.3) * u(rng);
    const InputVec in(10.0 + 3.0 * u(rng), 0.3 * u(rng), 0.3 * u(rng));
    const double yaw = 3.0 * u(rng), h = 0.01;
    model.set_yaw(yaw);
    const StateVec x1 = model.step(x, in, h);

    AlignedFlight f;
    f.t_s = {0.0, h};
    OutputVec y0, y1;
    y0 << x[mpc::kVx], x[mpc::kVy], x[mpc::kVz], x[mpc::kRoll], x[mpc::kPitch];
    y1.setZero();
    f.y = {y0, y1};
    Interval iv;
    iv.substeps = 1;
    iv.valid = true;
    iv.cos_yaw = std::cos(yaw);
    iv.sin_yaw = std::sin(yaw);
    f.intervals = {iv};
    f.substeps = {Substep{h, in[0], in[1], in[2]}};
    const PredictionResidual res{&f, 0, 1, 1.0, 1.0};
    double r[kNy];
    const ParamVec theta = to_vector(truth);
    ASSERT_TRUE(res(theta.data(), r));
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(r[c], x1[mpc::kVx + c], 1e-12);
    EXPECT_NEAR(r[kYRoll], x1[mpc::kRoll], 1e-12);
    EXPECT_NEAR(r[kYPitch], x1[mpc::kPitch], 1e-12);
  }
}

// ---- recovery -----------------------------------------------------------------------------------

TEST(ToolsIdentifyFit, RecoversKnownParametersWithin5PercentFromTheDefaults) {
  const mpc::Params truth_p = test::true_params();
  const Recording rec = test::simulate_flight(truth_p, test::FlightSpec{});
  Params p;
  const FitResult r = identify(rec, p, to_vector(mpc::Params{}));
  const ParamVec truth = to_vector(truth_p);
  print_fit("synthetic flight, 30 s, noise 2 mm/s + 0.5 mrad, 10-step windows:", truth, r);
  ASSERT_TRUE(r.usable) << r.solver_report;
  ASSERT_TRUE(r.covariance_ok);
  expect_within(truth, r.estimate, 0.05);
  // The defaults really are off (so the 5% test can fail) ...
  const ParamVec defaults = to_vector(mpc::Params{});
  int off = 0;
  for (int i = 0; i < kNp; ++i) off += std::abs(defaults[static_cast<std::size_t>(i)] - truth[static_cast<std::size_t>(i)]) > 0.05 * truth[static_cast<std::size_t>(i)];
  EXPECT_EQ(off, kNp);
  // ... the prediction improves on every channel, and the sigmas cover the error.
  for (int c = 0; c < kNy; ++c) {
    const auto u = static_cast<std::size_t>(c);
    EXPECT_LT(r.after_horizon.rms[u], r.before_horizon.rms[u]) << kChannelNames[c];
    EXPECT_LT(r.after_one_step.rms[u], r.before_one_step.rms[u]) << kChannelNames[c];
  }
  for (int i = 0; i < kNp; ++i) {
    const auto u = static_cast<std::size_t>(i);
    EXPECT_GT(r.stddev[u], 0.0);
    EXPECT_LT(std::abs(r.estimate[u] - truth[u]), 10.0 * r.stddev[u] + 1e-3 * truth[u]) << kParamNames[u];
  }
  // One-step velocity error after the fit is the noise floor: sqrt(2) * 2 mm/s.
  EXPECT_LT(r.after_one_step.rms[kYVx], 0.0035);
}

TEST(ToolsIdentifyFit, RecoversWithinFivePercentFromRecordedCsvFiles) {
  const mpc::Params truth_p = test::true_params();
  test::FlightSpec spec;
  spec.jitter_s = 0.003;  // the recorded odometry periods vary (0.8..19 ms were seen in real runs)
  spec.substep_s = 0.001; // a continuous-time plant ...
  spec.seed = 11;
  const std::string dir = temp_dir("csv");
  write_run(dir, test::simulate_flight(truth_p, spec), 1.5);
  const Recording rec = load_run(dir, 1.5);
  Params p;
  p.align.integration_step_s = 0.001;  // ... identified with a matching step
  const FitResult r = identify(rec, p, to_vector(mpc::Params{}));
  print_fit("recorded CSV pair, jittered odometry, 1 ms plant:", to_vector(truth_p), r);
  ASSERT_TRUE(r.usable);
  expect_within(to_vector(truth_p), r.estimate, 0.05);
  std::filesystem::remove_all(dir);
}

TEST(ToolsIdentifyFit, TheMpcsEulerStepIdentifiesTheEulerTimeConstantOfAContinuousPlant) {
  // A 1 ms (near-continuous) plant fitted with the MPC's 10 ms Euler step: the first-order pole
  // exp(-h/tau) is matched by 1 - h/tau_e, i.e. tau_e = h / (1 - exp(-h/tau)), a few % above tau.
  const mpc::Params truth_p = test::true_params();
  test::FlightSpec spec;
  spec.substep_s = 0.001;
  spec.duration_s = 20.0;
  const FitResult r = identify(test::simulate_flight(truth_p, spec), Params{}, to_vector(mpc::Params{}));
  ASSERT_TRUE(r.usable);
  const double h = 0.01;
  for (int i : {kRollTau, kPitchTau}) {
    const double tau = to_vector(truth_p)[static_cast<std::size_t>(i)];
    const double tau_e = h / (1.0 - std::exp(-h / tau));
    std::printf("%s: continuous %.4f s, Euler-equivalent %.4f s, identified %.4f s\n", kParamNames[static_cast<std::size_t>(i)],
                tau, tau_e, r.estimate[static_cast<std::size_t>(i)]);
    EXPECT_NEAR(r.estimate[static_cast<std::size_t>(i)], tau_e, 0.01 * tau_e);
  }
}

TEST(ToolsIdentifyFit, DelaySearchFindsTheCommandDelay) {
  const mpc::Params truth_p = test::true_params();
  test::FlightSpec spec;
  spec.duration_s = 15.0;
  spec.command_delay_s = 0.02;
  const Recording rec = test::simulate_flight(truth_p, spec);
  Params p;
  const FitResult no_search = identify(rec, p, to_vector(mpc::Params{}));
  p.delay_search_max_s = 0.04;
  p.delay_search_step_s = 0.01;
  const FitResult r = identify(rec, p, to_vector(mpc::Params{}));
  EXPECT_NEAR(r.command_delay_s, 0.02, 1e-9);
  EXPECT_LT(r.final_cost, 0.5 * no_search.final_cost);
  expect_within(to_vector(truth_p), r.estimate, 0.05);
}

TEST(ToolsIdentifyFit, FixedParametersStayAndUnknownNamesAreRejected) {
  const Recording rec = test::simulate_flight(test::true_params(), test::FlightSpec{10.0});
  Params p;
  p.fixed = "thrust_scale,drag";
  const ParamVec init = to_vector(mpc::Params{});
  const FitResult r = identify(rec, p, init);
  EXPECT_EQ(r.estimate[kThrustScale], init[kThrustScale]);
  for (int i = kDragX; i <= kDragZ; ++i) EXPECT_EQ(r.estimate[static_cast<std::size_t>(i)], init[static_cast<std::size_t>(i)]);
  EXPECT_TRUE(r.fixed[kDragY]);
  EXPECT_NE(r.estimate[kRollTau], init[kRollTau]);  // the attitude loop is still fitted
  p.fixed = "roll_tau";
  expect_throw_containing([&] { identify(rec, p, init); }, {"unknown parameter 'roll_tau'", "roll_time_constant_s"});
}

// ---- the written MPC config ---------------------------------------------------------------------

TEST(ToolsIdentifyConfig, KeepsTheBaseConfigAndReplacesOnlyTheModel) {
  const std::string base =
      "# The edge MPC\nnamespace: uav1\ncontroller_id: mpc-a\nhorizon_steps: 80\ndt_s: 0.01\n"
      "delay:\n  compensation: true   # keep\nmetrics:\n  port: 9103\n";
  const mpc::Params b = mpc_params_from_yaml(base, "mpc.yaml");
  EXPECT_EQ(b.horizon_steps, 80);
  EXPECT_EQ(b.roll_gain, 1.0);  // not in the base: the MPC default
  const mpc::Params id = with_model(b, to_vector(test::true_params()));
  const std::string out = render_mpc_config(base, id, "written by a test");
  EXPECT_EQ(out.rfind("# written by a test\n", 0), 0u);
  EXPECT_NE(out.find("compensation: true   # keep"), std::string::npos) << "base text and comments kept";
  EXPECT_NE(out.find("controller_id: mpc-a"), std::string::npos);
  const mpc::Params back = mpc_params_from_yaml(out, "out");
  EXPECT_EQ(back.horizon_steps, 80);
  EXPECT_DOUBLE_EQ(back.pitch_time_constant_s, 0.12);
  EXPECT_EQ(back.drag_coefficients_1ps, (std::vector<double>{0.15, 0.25, 0.10}));
  EXPECT_TRUE(mpc::validate(back).empty());

  // A base that already has a model (nested and flat keys): replaced, nothing duplicated.
  const std::string with_model_text = "dt_s: 0.01\nmodel:\n  roll_gain: 2.0\n  thrust_scale: 1.3\nmodel.pitch_gain: 3.0\n";
  const std::string out2 = render_mpc_config(with_model_text, id, "x");
  const mpc::Params back2 = mpc_params_from_yaml(out2, "out2");
  EXPECT_DOUBLE_EQ(back2.roll_gain, 0.9);
  EXPECT_DOUBLE_EQ(back2.pitch_gain, 1.1);
  EXPECT_DOUBLE_EQ(back2.thrust_scale, 0.92);
  EXPECT_EQ(out2.find("model.pitch_gain"), std::string::npos);

  // No base: only the model section, itself a valid MPC config.
  const mpc::Params back3 = mpc_params_from_yaml(render_mpc_config("", id, "x"), "out3");
  EXPECT_DOUBLE_EQ(back3.roll_time_constant_s, 0.15);
  EXPECT_EQ(back3.horizon_steps, mpc::Params{}.horizon_steps);

  expect_throw_containing([] { mpc_params_from_yaml("model:\n  roll_gain: 9.0\n", "bad.yaml"); },
                          {"bad.yaml", "model.roll_gain"});
  expect_throw_containing([] { mpc_params_from_yaml("a: [1,\n", "broken.yaml"); }, {"broken.yaml", "line"});
}

// ---- closed loop: identified parameters track no worse than the defaults ------------------------

/// RMS position error of the MPC flying the paper's circle (r 2 m, 20 s period) for `seconds`
/// against the plant `truth` (Eq. 1), with `model` as the controller's parameters.
double circle_rms(const mpc::Params& truth, const mpc::Params& controller_params, double seconds) {
  constexpr double kPi = 3.14159265358979323846;
  const auto circle = [&](double t_s) {
    const double r = 2.0, w = 2.0 * kPi / 20.0;
    ReferenceSample s;
    s.p_W = {r * std::cos(w * t_s), r * std::sin(w * t_s), 2.0};
    s.v_W = {-r * w * std::sin(w * t_s), r * w * std::cos(w * t_s), 0.0};
    s.a_W = {-r * w * w * std::cos(w * t_s), -r * w * w * std::sin(w * t_s), 0.0};
    return s;
  };
  mpc::Controller c(controller_params);
  mpc::Model plant = mpc::Model::from(truth);
  StateVec x = StateVec::Zero();
  x.segment<3>(mpc::kPx) = circle(0.0).p_W;
  x.segment<3>(mpc::kVx) = circle(0.0).v_W;
  double yaw = 0.0, se = 0.0;
  int n = 0;
  const double dt = controller_params.dt_s;
  const int steps = static_cast<int>(std::lround(seconds / dt));
  for (int i = 0; i < steps; ++i) {
    const TimeNs t_ns = s_to_ns(i * dt);
    OdometrySample o;
    o.stamp_ns = t_ns;
    o.p_W = x.segment<3>(mpc::kPx);
    o.v_W = x.segment<3>(mpc::kVx);
    o.q_W_B = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(x[mpc::kPitch], Eigen::Vector3d::UnitY()) *
              Eigen::AngleAxisd(x[mpc::kRoll], Eigen::Vector3d::UnitX());
    ReferencePreview ref;
    ref.stamp_ns = t_ns;
    ref.dt_s = dt;
    const int np = static_cast<int>(std::lround(controller_params.reference_preview_s / dt)) + 1;
    for (int k = 0; k < np; ++k) {
      ReferenceSample s = circle(i * dt + k * dt);
      s.t_ns = t_ns + s_to_ns(k * dt);
      ref.samples.push_back(s);
    }
    const mpc::Result& r = c.step(o, ref, t_ns, 0.0);
    EXPECT_NE(r.status, mpc::Status::kSafePlan);
    const PlanStep& u = r.plan[0];
    plant.set_yaw(yaw);
    x = plant.step(x, InputVec(u.thrust_mps2, u.roll_rad, u.pitch_rad), dt);
    yaw = wrap_pi(yaw + dt * u.yaw_rate_rad_s);
    if (i * dt >= 1.0) {
      se += (x.segment<3>(mpc::kPx) - circle((i + 1) * dt).p_W).squaredNorm();
      ++n;
    }
  }
  return std::sqrt(se / n);
}

TEST(ToolsIdentifyClosedLoop, IdentifiedParametersTrackNoWorseThanTheDefaults) {
  const mpc::Params truth = test::true_params();
  const FitResult r = identify(test::simulate_flight(truth, test::FlightSpec{}), Params{}, to_vector(mpc::Params{}));
  ASSERT_TRUE(r.usable);
  const mpc::Params defaults;
  const mpc::Params identified = with_model(defaults, r.estimate);
  const double rms_default = circle_rms(truth, defaults, 20.0);
  const double rms_identified = circle_rms(truth, identified, 20.0);
  std::printf("circle (r 2 m, 20 s) against the true model: RMS error defaults %.4f m, identified %.4f m\n",
              rms_default, rms_identified);
  EXPECT_LE(rms_identified, rms_default * 1.05);
  EXPECT_LT(rms_identified, 0.05);
}

}  // namespace
}  // namespace edgefly::identify
