// `--solve-once`: one solve from a JSON description, for scripting and debugging without DDS.
//
// Input:  {"params": {"key": value, ...} or ["key=value", ...],            (optional overrides)
//          "state": {"p_W": [3], "v_W": [3], "roll_rad", "pitch_rad", "yaw_rad"}   or
//                   {"p_W", "v_W", "q_W_B": [w, x, y, z]},
//          "reference": [{"t_s", "p_W", "v_W"?, "a_W"?, "yaw_rad"?, "yaw_rate_rad_s"?}, ...],
//          "u_prev": [T, phi_ref, theta_ref]?}                            (input last sent; default hover)
//   Times are relative to the state (t = 0); a single reference sample is a set point.
// Output: {"status", "status_name", "iterations", "cost", "max_defect", "solve_time_us", "backend",
//          "first_input": {"thrust_mps2", "roll_rad", "pitch_rad", "yaw_rate_rad_s"}}
#pragma once

#include <string>

namespace edgefly::mpc {

/// Throws params::ConfigError for bad parameters and std::invalid_argument for malformed JSON input.
std::string solve_once_json(const std::string& input_json);

}  // namespace edgefly::mpc
