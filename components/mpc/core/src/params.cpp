// The MPC's configuration schema: every key declared once, with range, help and cross-field rules.
#include <edgefly/mpc/params.hpp>

#include <cmath>
#include <sstream>

namespace edgefly::mpc {
namespace {

std::string num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

}  // namespace

void bind(params::Table& t, Params& p) {
  t.add("horizon_steps", &p.horizon_steps, "N: prediction steps (MpcCommand.plan holds at most 400)", 1,
        kMaxHorizonSteps);
  t.add("dt_s", &p.dt_s, "[s] discretisation step of the model (forward Euler) and of the plan", 1e-3, 0.1);
  t.add("solver", &p.solver, "optimiser backend", {"riccati", "ceres"});

  t.add("model.drag_coefficients_1ps", &p.drag_coefficients_1ps,
        "[1/s] linear drag Ax, Ay, Az (world frame); the default is generic, the shipped Firefly's identified "
        "model is in bringup/uav1/mpc.yaml (edgefly-identify, docs/identify.md)",
        3, 0.0, 5.0);
  t.add("model.roll_gain", &p.roll_gain, "K_phi: steady-state roll per roll reference", 0.2, 5.0);
  t.add("model.pitch_gain", &p.pitch_gain, "K_theta: steady-state pitch per pitch reference", 0.2, 5.0);
  t.add("model.roll_time_constant_s", &p.roll_time_constant_s, "[s] tau_phi of the closed attitude loop", 0.01,
        2.0);
  t.add("model.pitch_time_constant_s", &p.pitch_time_constant_s, "[s] tau_theta of the closed attitude loop",
        0.01, 2.0);
  t.add("model.thrust_scale", &p.thrust_scale, "actual acceleration per commanded mass-normalised thrust", 0.2,
        5.0);

  t.add("weights.position", &p.weight_position, "Qx diagonal for p_W x, y, z [1/m^2]", 3, 0.0, 1e6);
  t.add("weights.velocity", &p.weight_velocity, "Qx diagonal for v_W x, y, z [s^2/m^2]", 3, 0.0, 1e6);
  t.add("weights.attitude", &p.weight_attitude, "Qx diagonal for roll, pitch [1/rad^2]", 2, 0.0, 1e6);
  t.add("weights.input", &p.weight_input, "Qu diagonal for T, phi_ref, theta_ref (deviation from u_d)", 3, 0.0,
        1e6);
  t.add("weights.input_rate", &p.weight_input_rate, "Qdu diagonal for T, phi_ref, theta_ref (step change)", 3,
        1e-6, 1e6);

  t.add("bounds.thrust_min_mps2", &p.thrust_min_mps2, "[m/s^2] lowest mass-normalised thrust", 0.0, 100.0);
  t.add("bounds.thrust_max_mps2", &p.thrust_max_mps2, "[m/s^2] highest mass-normalised thrust", 0.0, 100.0);
  t.add("bounds.max_tilt_rad", &p.max_tilt_rad, "[rad] bound on |phi_ref| and |theta_ref|", 0.01, 1.2);

  t.add("reference.feedforward", &p.feedforward,
        "derive the attitude and input references from the reference acceleration (else level, hover)");
  t.add("reference.preview_s", &p.reference_preview_s,
        "[s] reference preview length the generator sends; must cover N*dt (+ max delay)", 0.0, 60.0);

  t.add("yaw.gain_1ps", &p.yaw_gain_1ps, "[1/s] k_yaw of the yaw-rate command", 0.0, 20.0);
  t.add("yaw.max_rate_rad_s", &p.max_yaw_rate_rad_s, "[rad/s] clamp of the yaw-rate command", 0.0, 10.0);

  t.add("delay.compensation", &p.delay_compensation,
        "predict the measured state forward by the loop delay with the inputs already sent");
  t.add("delay.max_s", &p.max_delay_s, "[s] largest delay compensated (larger ones are clamped)", 0.0, 2.0);
  t.add("delay.applied_feedback", &p.applied_feedback,
        "predict with what the relay reports the vehicle flew (its status: plan and step, or its own FALLBACK/LAND "
        "input), not with every plan sent");
  t.add("delay.feedback_max_age_s", &p.feedback_max_age_s,
        "[s] relay feedback older than this (robot clock, against the odometry stamp) is not used", 0.01, 10.0);

  t.add("solver_options.scheme", &p.scheme,
        "riccati: sqp = SQP iterations until tolerance (at most max_iterations); rti = real-time iteration, "
        "one SQP iteration per sample from the shifted warm start, KKT residual reported",
        {"sqp", "rti"});
  t.add("solver_options.max_iterations", &p.max_iterations,
        "riccati sqp: SQP iterations per solve (rti: always 1); ceres: LM iterations per Solve call", 1, 1000);
  t.add("solver_options.tolerance", &p.tolerance, "riccati convergence: max |SQP step| and max |dynamics defect|",
        1e-14, 1.0);
  t.add("solver_options.qp_max_iterations", &p.qp_max_iterations,
        "riccati: active-set iterations per QP (each one Riccati pass)", 1, 1000);
  t.add("solver_options.ceres_outer_iterations", &p.ceres_outer_iterations,
        "ceres: augmented-Lagrangian multiplier updates (one Solve each)", 1, 100);
  t.add("solver_options.ceres_penalty", &p.ceres_penalty, "ceres: augmented-Lagrangian penalty mu", 1.0, 1e12);
  t.add("solver_options.ceres_defect_tolerance", &p.ceres_defect_tolerance,
        "ceres: outer loop stops when max |dynamics defect| is below this", 1e-14, 1.0);
  t.add("solver_options.ceres_gradient_tolerance", &p.ceres_gradient_tolerance,
        "ceres: LM stops when max |projected gradient| of the augmented-Lagrangian objective is below this",
        1e-16, 1.0);

  t.rule([&p]() -> std::optional<std::string> {
    if (p.thrust_min_mps2 < p.thrust_max_mps2) return std::nullopt;
    return "bounds.thrust_min_mps2: " + num(p.thrust_min_mps2) + " is not below bounds.thrust_max_mps2 " +
           num(p.thrust_max_mps2) + " (make thrust_min < thrust_max)";
  });
  t.rule([&p]() -> std::optional<std::string> {
    const double hover = kGravity_mps2 / p.thrust_scale;
    if (hover > p.thrust_min_mps2 && hover < p.thrust_max_mps2) return std::nullopt;
    return "bounds.thrust_min_mps2/thrust_max_mps2: hover thrust g/thrust_scale = " + num(hover) +
           " is outside [" + num(p.thrust_min_mps2) + ", " + num(p.thrust_max_mps2) +
           "] (widen the thrust bounds or fix model.thrust_scale)";
  });
  t.rule([&p]() -> std::optional<std::string> {
    const double need = p.horizon_steps * p.dt_s + (p.delay_compensation ? p.max_delay_s : 0.0);
    if (p.reference_preview_s + 1e-9 >= need) return std::nullopt;
    return "reference.preview_s: " + num(p.reference_preview_s) + " s is shorter than horizon_steps*dt_s" +
           (p.delay_compensation ? std::string(" + delay.max_s") : std::string()) + " = " + num(need) +
           " s (lengthen the reference preview or shorten the horizon)";
  });
  t.rule([&p]() -> std::optional<std::string> {
    // Forward Euler of the first-order attitude loop is unstable for dt > 2 tau.
    const double tau = std::min(p.roll_time_constant_s, p.pitch_time_constant_s);
    if (p.dt_s < tau) return std::nullopt;
    return "dt_s: " + num(p.dt_s) + " s is not below the attitude time constant " + num(tau) +
           " s (forward Euler needs dt_s < tau; lower dt_s)";
  });
}

std::vector<std::string> validate(const Params& params) {
  Params copy = params;  // bind() takes the field values as defaults; validate a copy
  params::Table table;
  bind(table, copy);
  return table.validate();
}

void validate_or_throw(const Params& params) {
  const auto errors = validate(params);
  if (!errors.empty()) throw params::ConfigError(params::join(errors));
}

}  // namespace edgefly::mpc
