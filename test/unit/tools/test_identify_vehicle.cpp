// edgefly-identify against the vehicle simulator core (the URDF Firefly with its onboard attitude
// controller, motor lag, rotor and body drag, RK4 at 1 kHz; no DDS): the MPC with its defaults flies
// a figure eight and is recorded, the model is identified from that recording, and the same flight
// with the identified model must track no worse (RMS <= 1.05 x). Deterministic, unlike a real loop.
#include <edgefly/identify/identify.hpp>
#include <edgefly/mpc/controller.hpp>
#include <edgefly/state_publisher/vehicle.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace edgefly::identify {
namespace {

constexpr double kPi = 3.14159265358979323846;

/// Figure eight at 2 m: x = 2 sin(w t), y = 1 sin(2 w t), period 12 s (speeds up to ~1.3 m/s).
ReferenceSample figure8(double t_s) {
  const double w = 2.0 * kPi / 12.0, ax = 2.0, ay = 1.0;
  ReferenceSample s;
  s.p_W = {ax * std::sin(w * t_s), ay * std::sin(2 * w * t_s), 2.0};
  s.v_W = {ax * w * std::cos(w * t_s), 2 * ay * w * std::cos(2 * w * t_s), 0.0};
  s.a_W = {-ax * w * w * std::sin(w * t_s), -4 * ay * w * w * std::sin(2 * w * t_s), 0.0};
  return s;
}

struct Flight {
  Recording recording;
  double rms_error_m = 0.0;  // after the first 2 s
};

/// The MPC (`params`) flies the figure eight against the simulated Firefly for `seconds`, one
/// odometry sample and one command every dt_s, both recorded as the recorder does.
Flight fly(const mpc::Params& params, double seconds) {
  const vehicle::VehicleParams airframe = vehicle::load_urdf_file(EDGEFLY_FIREFLY_URDF);
  vehicle::SimParams sim;
  sim.start_hovering = true;
  sim.initial_p_W = {0.0, 0.0, 2.0};
  vehicle::Vehicle v(airframe, sim);
  mpc::Controller c(params);
  Flight f;
  const double dt = params.dt_s;
  double se = 0.0;
  int n = 0;
  const int steps = static_cast<int>(std::lround(seconds / dt));
  const int np = static_cast<int>(std::lround(params.reference_preview_s / dt)) + 1;
  for (int i = 0; i < steps; ++i) {
    const TimeNs t_ns = s_to_ns(i * dt);
    const OdometrySample o = v.odometry(t_ns);
    const Eigen::Vector3d rpy = euler_zyx_rad(o.q_W_B);
    OdometryRow row;
    row.t_s = i * dt;
    for (int k = 0; k < 3; ++k) {
      row.p_W[k] = o.p_W[k];
      row.v_W[k] = o.v_W[k];
    }
    row.roll_rad = rpy.x();
    row.pitch_rad = rpy.y();
    row.yaw_rad = rpy.z();
    f.recording.odometry.push_back(row);

    ReferencePreview ref;
    ref.stamp_ns = t_ns;
    ref.dt_s = dt;
    for (int k = 0; k < np; ++k) {
      ReferenceSample s = figure8((i + k) * dt);
      s.t_ns = t_ns + s_to_ns(k * dt);
      ref.samples.push_back(s);
    }
    const mpc::Result& r = c.step(o, ref, t_ns, 0.0);
    EXPECT_NE(r.status, mpc::Status::kSafePlan) << r.safe_plan_reason;
    AttitudeThrustCommand cmd;
    cmd.stamp_ns = t_ns;
    cmd.roll_rad = r.plan[0].roll_rad;
    cmd.pitch_rad = r.plan[0].pitch_rad;
    cmd.yaw_rate_rad_s = r.plan[0].yaw_rate_rad_s;
    cmd.thrust_n = r.plan[0].thrust_mps2 * airframe.mass_kg;
    EXPECT_TRUE(v.apply(cmd));
    f.recording.commands.push_back({i * dt, cmd.roll_rad, cmd.pitch_rad, cmd.yaw_rate_rad_s, r.plan[0].thrust_mps2});
    v.advance(dt);
    if (i * dt >= 2.0) {
      se += (v.state().p_W - figure8((i + 1) * dt).p_W).squaredNorm();
      ++n;
    }
  }
  f.rms_error_m = std::sqrt(se / n);
  return f;
}

TEST(ToolsIdentifyVehicle, IdentifiedModelFliesTheSimulatedFireflyNoWorseThanTheDefaults) {
  const mpc::Params defaults;
  const Flight a = fly(defaults, 24.0);
  // EDGEFLY_IDENTIFY_DUMP=DIR keeps the recording (to run edgefly-identify on it by hand).
  if (const char* dir = std::getenv("EDGEFLY_IDENTIFY_DUMP")) write_run(dir, a.recording, 1.5);
  // The first second is a tilt-saturated catch-up (the figure eight starts at 1.5 m/s, the vehicle
  // at rest), where the onboard rate loop, not Eq. 1, shapes the attitude: leave it out.
  Params p;
  p.align.start_s = 3.0;
  const FitResult r = identify(a.recording, p, to_vector(defaults));
  std::printf("%s", format_report(r, p.horizon_steps).c_str());
  ASSERT_TRUE(r.usable);
  // The onboard attitude loop is tuned to K ~ 1, tau ~ 0.1 s (attitude_controller.hpp).
  for (int i : {kRollGain, kPitchGain}) EXPECT_NEAR(r.estimate[static_cast<std::size_t>(i)], 1.0, 0.1);
  for (int i : {kRollTau, kPitchTau}) EXPECT_NEAR(r.estimate[static_cast<std::size_t>(i)], 0.1, 0.03);
  EXPECT_NEAR(r.estimate[kThrustScale], 1.0, 0.05);
  for (int c = 0; c < kNy; ++c)
    EXPECT_LE(r.after_horizon.rms[static_cast<std::size_t>(c)], r.before_horizon.rms[static_cast<std::size_t>(c)])
        << kChannelNames[c];

  const Flight b = fly(with_model(defaults, r.estimate), 24.0);
  std::printf("figure eight on the simulated Firefly: RMS error defaults %.4f m, identified %.4f m\n", a.rms_error_m,
              b.rms_error_m);
  EXPECT_LE(b.rms_error_m, 1.05 * a.rms_error_m);
}

}  // namespace
}  // namespace edgefly::identify
