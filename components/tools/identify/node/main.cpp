// edgefly-identify: fits the MPC's model constants (paper Eq. 1) to a recorded flight and writes an
// MPC config with the identified model.*. Command line -> identify::Params, load, fit, report, write.
//   edgefly-identify runs/<run> --base-config bringup/uav1/mpc.yaml --out mpc-identified.yaml
// Exit codes: 0 written/printed, 2 bad command line or input (message names file/row/column or key),
// 1 the fit is unusable or gives a model the MPC would reject.
#include <edgefly/identify/identify.hpp>
#include <edgefly/identify/mpc_config.hpp>
#include <edgefly/identify/recording.hpp>

#include <CLI/CLI.hpp>

#include <iostream>
#include <sstream>

namespace id = edgefly::identify;

int main(int argc, char** argv) {
  id::Params p;
  edgefly::params::Table table;
  id::bind(table, p);

  std::string run_dir, base_config, out_path, json_path;
  std::vector<std::string> fix;
  CLI::App cli{
      "Identifies the MPC model (paper Eq. 1: drag A, attitude gains K, time constants tau, thrust scale) from a "
      "recorded flight (the recorder's odometry.csv + attitude_command.csv) as a Ceres least-squares fit of "
      "multi-step prediction errors, prints the fit with residual statistics and writes an MPC config.",
      "edgefly-identify"};
  cli.add_option("run_dir", run_dir, "run folder written by edgefly-recorder (odometry.csv, attitude_command.csv)")
      ->required();
  cli.add_option("--base-config", base_config,
                 "MPC config (e.g. bringup/uav1/mpc.yaml): initial guess, dt_s, and the rest of the written file");
  cli.add_option("--out", out_path, "write the MPC config with the identified model.* here (a complete --config)");
  cli.add_option("--report-json", json_path, "write the fit (parameters, sigmas, residual RMS) as JSON here");
  cli.add_option("--mass-kg", p.mass_kg, "vehicle mass: thrust_n / mass = mass-normalised thrust")->capture_default_str();
  cli.add_option("--horizon-steps", p.horizon_steps, "prediction window M in odometry intervals (1 = one-step fit)")
      ->capture_default_str();
  cli.add_option("--window-stride", p.window_stride, "a window starts every this many intervals")->capture_default_str();
  auto* step_opt = cli.add_option("--integration-step-s", p.align.integration_step_s,
                                  "Euler substep [s] (default: the base config's dt_s, the MPC's own discretisation)");
  cli.add_option("--command-delay-s", p.align.command_delay_s, "a command stamped t acts from t + this [s]")
      ->capture_default_str();
  cli.add_option("--delay-search-max-s", p.delay_search_max_s,
                 "> 0: fit command delays 0..this [s] and keep the best")->capture_default_str();
  cli.add_option("--delay-search-step-s", p.delay_search_step_s, "grid step of the delay search [s]")
      ->capture_default_str();
  cli.add_option("--min-altitude-m", p.align.min_altitude_m, "drop samples below this z [m] (ground contact)")
      ->capture_default_str();
  cli.add_option("--min-thrust-mps2", p.align.min_thrust_mps2, "drop intervals with less commanded thrust [m/s^2]")
      ->capture_default_str();
  cli.add_option("--max-gap-s", p.align.max_gap_s, "drop odometry intervals longer than this [s]")->capture_default_str();
  cli.add_option("--start-s", p.align.start_s, "use data from this t_s on")->capture_default_str();
  cli.add_option("--end-s", p.align.end_s, "use data up to this t_s (0 = to the end)")->capture_default_str();
  cli.add_option("--fix", fix,
                 "hold a parameter at the base value (repeatable): drag, drag_x, drag_y, drag_z, roll_gain, pitch_gain, "
                 "roll_time_constant_s, pitch_time_constant_s, thrust_scale");
  cli.add_option("--sigma-velocity-mps", p.sigma_velocity_mps, "residual scale of the velocity channels [m/s]")
      ->capture_default_str();
  cli.add_option("--sigma-attitude-rad", p.sigma_attitude_rad, "residual scale of roll and pitch [rad]")
      ->capture_default_str();
  cli.add_option("--loss", p.loss, "robust loss per window: none | huber | cauchy")->capture_default_str();
  cli.add_option("--loss-scale", p.loss_scale, "robust loss kink: window RMS in sigmas")->capture_default_str();
  cli.add_option("--max-iterations", p.max_iterations, "Levenberg-Marquardt iterations")->capture_default_str();
  cli.add_option("--threads", p.threads, "Ceres threads")->capture_default_str();
  bool print_keys = false;
  cli.add_flag("--print-keys", print_keys, "print the options as a table (key, type, default, range, help) and exit");

  try {
    cli.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return cli.exit(e);
  } catch (const CLI::ParseError& e) {
    if (print_keys) {
      std::cout << table.markdown();
      return 0;
    }
    cli.exit(e);
    return 2;
  }
  if (print_keys) {
    std::cout << table.markdown();
    return 0;
  }
  for (const auto& f : fix) p.fixed += (p.fixed.empty() ? "" : ",") + f;

  try {
    if (const auto errors = table.validate(); !errors.empty()) {
      std::cerr << "edgefly-identify: invalid options:\n" << edgefly::params::join(errors) << "\n";
      return 2;
    }
    // 1. The base MPC config: initial guess, the MPC's dt_s and the rest of the written file.
    std::string base_text;
    edgefly::mpc::Params base;
    if (!base_config.empty()) {
      base_text = id::read_text_file(base_config);
      base = id::mpc_params_from_yaml(base_text, base_config);
    }
    if (step_opt->count() == 0) p.align.integration_step_s = base.dt_s;

    // 2. The recording.
    const id::Recording rec = id::load_run(run_dir, p.mass_kg);
    std::cout << "edgefly-identify: " << run_dir << ": " << rec.odometry.size() << " odometry rows ("
              << rec.odometry.front().t_s << " .. " << rec.odometry.back().t_s << " s), " << rec.commands.size()
              << " commands; mass " << p.mass_kg << " kg, Euler step " << p.align.integration_step_s << " s\n";
    if (rec.odometry_reordered || rec.commands_reordered)
      std::cout << "note: sorted by t_s (" << rec.odometry_reordered << " odometry, " << rec.commands_reordered
                << " command rows were out of order)\n";

    // 3. The fit.
    const id::FitResult r = id::identify(rec, p, id::to_vector(base));
    std::cout << id::format_report(r, p.horizon_steps);
    if (!json_path.empty()) id::write_text_file(json_path, id::report_json(r, p.horizon_steps) + "\n");
    if (!r.usable) {
      std::cerr << "edgefly-identify: the fit is not usable (" << r.solver_report
                << "); nothing written. Check the data (a hover-only flight does not excite the model)\n";
      return 1;
    }

    // 4. The identified MPC config, checked by the MPC's own schema before it is written.
    const edgefly::mpc::Params identified = id::with_model(base, r.estimate);
    if (const auto errors = edgefly::mpc::validate(identified); !errors.empty()) {
      std::cerr << "edgefly-identify: the MPC would reject the identified model; nothing written:\n"
                << edgefly::params::join(errors) << "\n";
      return 1;
    }
    if (!out_path.empty()) {
      std::ostringstream header;
      header << "MPC config written by edgefly-identify from the flight " << run_dir << "\n"
             << "base: " << (base_config.empty() ? std::string("(MPC defaults)") : base_config)
             << "; only model.* differs from it\n"
             << p.horizon_steps << "-step prediction RMS before -> after: vx " << r.before_horizon.rms[id::kYVx] << " -> "
             << r.after_horizon.rms[id::kYVx] << " m/s, roll " << r.before_horizon.rms[id::kYRoll] << " -> "
             << r.after_horizon.rms[id::kYRoll] << " rad\n";
      id::write_text_file(out_path, id::render_mpc_config(base_text, identified, header.str()));
      std::cout << "wrote " << out_path << " (edgefly-mpc --config " << out_path << ")\n";
    }
    return 0;
  } catch (const id::InputError& e) {
    std::cerr << "edgefly-identify: " << e.what() << "\n";
    return 2;
  } catch (const edgefly::params::ConfigError& e) {
    std::cerr << "edgefly-identify: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "edgefly-identify: error: " << e.what() << "\n";
    return 1;
  }
}
