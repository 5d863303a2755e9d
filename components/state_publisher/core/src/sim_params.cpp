// The simulator's configuration schema: every SimParams key declared once with its default,
// range and help (the node's --help, docs and the Helm schema are generated from this).
#include "edgefly/state_publisher/vehicle.hpp"

#include <algorithm>
#include <string>

namespace edgefly::vehicle {
namespace {
constexpr double kPi = 3.14159265358979323846;
}

void bind(params::Table& t, SimParams& s) {
  t.add("sim.rate_hz", &s.rate_hz, "internal RK4 + attitude controller rate [Hz]", 500.0, 20000.0);
  t.add("sim.initial_p_W", &s.initial_p_W, "start position, world ENU [m]; z = 0 starts on the ground", 3, -1e4, 1e4);
  t.add("sim.initial_yaw_rad", &s.initial_yaw_rad, "start heading [rad]", -kPi, kPi);
  t.add("sim.start_hovering", &s.start_hovering,
        "start airborne at hover rotor speeds holding a level hover command (needs initial z > 0)");
  t.add("sim.gravity_mps2", &s.gravity_mps2, "gravity [m/s^2]", 0.0, 30.0);
  t.add("sim.rotor_drag", &s.rotor_drag, "RotorS in-plane rotor drag (URDF rotor_drag_coefficient)");
  t.add("sim.body_drag", &s.body_drag, "linear body drag -diag(body_drag) v_air_B (URDF body_drag)");
  t.add("sim.ground_contact", &s.ground_contact, "flat ground at z = 0 (vehicle rests on it, landed state)");
  t.add("sim.wind.mean_W", &s.wind.mean_W, "constant wind, world ENU [m/s]", 3, -50.0, 50.0);
  t.add("sim.wind.gust_std_mps", &s.wind.gust_std_mps, "gust std per axis [m/s]; 0 = no gusts", 0.0, 20.0);
  t.add("sim.wind.gust_time_constant_s", &s.wind.gust_time_constant_s, "gust correlation time [s]", 0.01, 1000.0);
  t.add("sim.wind.seed", &s.wind.seed, "gust random seed", 0);
  t.add("sim.noise.position_std_m", &s.noise.position_std_m, "odometry position noise std [m]", 0.0, 10.0);
  t.add("sim.noise.velocity_std_mps", &s.noise.velocity_std_mps, "odometry velocity noise std [m/s]", 0.0, 10.0);
  t.add("sim.noise.attitude_std_rad", &s.noise.attitude_std_rad, "odometry attitude noise std per axis [rad]", 0.0, 0.5);
  t.add("sim.noise.rate_std_rad_s", &s.noise.rate_std_rad_s, "odometry body-rate noise std [rad/s]", 0.0, 10.0);
  t.add("sim.noise.seed", &s.noise.seed, "odometry noise random seed", 0);
  t.add("sim.max_roll_pitch_cmd_rad", &s.max_roll_pitch_cmd_rad, "commands with abs(roll) or abs(pitch) above are dropped [rad]",
        0.01, 1.5);
  t.add("sim.max_yaw_rate_cmd_rad_s", &s.max_yaw_rate_cmd_rad_s, "commands with abs(yaw_rate) above are dropped [rad/s]",
        0.01, 20.0);
  t.add("sim.attitude.angle_gain_rp_1_s", &s.attitude.angle_gain_rp_1_s,
        "roll/pitch attitude P gain [1/s] (closed-loop ~1/tau)", 0.1, 100.0);
  t.add("sim.attitude.rate_gain_rp_1_s", &s.attitude.rate_gain_rp_1_s, "roll/pitch rate P gain [1/s]", 1.0, 500.0);
  t.add("sim.attitude.rate_gain_yaw_1_s", &s.attitude.rate_gain_yaw_1_s, "yaw rate P gain [1/s]", 0.1, 200.0);
  t.add("sim.attitude.max_rate_rp_rad_s", &s.attitude.max_rate_rp_rad_s, "roll/pitch rate command clamp [rad/s]", 0.1,
        50.0);

  t.rule([&s]() -> std::optional<std::string> {
    if (s.ground_contact && s.initial_p_W.size() == 3 && s.initial_p_W[2] < 0.0) {
      return "sim.initial_p_W: z = " + std::to_string(s.initial_p_W[2]) +
             " is below the ground (set z >= 0 or sim.ground_contact=false)";
    }
    return std::nullopt;
  });
  t.rule([&s]() -> std::optional<std::string> {
    if (s.start_hovering && s.ground_contact && s.initial_p_W.size() == 3 && !(s.initial_p_W[2] > 0.0)) {
      return "sim.start_hovering: needs sim.initial_p_W z > 0 (got " + std::to_string(s.initial_p_W[2]) +
             "; raise z or set sim.start_hovering=false)";
    }
    return std::nullopt;
  });
  t.rule([&s]() -> std::optional<std::string> {
    // Cascade: the rate loop must be clearly faster than the attitude loop, or the closed loop is
    // an underdamped second-order system instead of the first-order lag the MPC assumes.
    if (s.attitude.rate_gain_rp_1_s < 3.0 * s.attitude.angle_gain_rp_1_s) {
      return "sim.attitude.rate_gain_rp_1_s: " + std::to_string(s.attitude.rate_gain_rp_1_s) +
             " must be >= 3 x sim.attitude.angle_gain_rp_1_s (" + std::to_string(s.attitude.angle_gain_rp_1_s) + ")";
    }
    return std::nullopt;
  });
  t.rule([&s]() -> std::optional<std::string> {
    // Explicit discrete P loops at the sim rate stay well damped only while gain * dt << 1.
    const double k = std::max(s.attitude.rate_gain_rp_1_s, s.attitude.rate_gain_yaw_1_s);
    if (s.rate_hz < 5.0 * k) {
      return "sim.rate_hz: " + std::to_string(s.rate_hz) + " must be >= 5 x the largest rate gain (" +
             std::to_string(k) + " 1/s); raise sim.rate_hz or lower the gain";
    }
    return std::nullopt;
  });
}

void bind(params::Table& t, UrdfOptions& u) {
  t.add("urdf.base_link", &u.base_link, "URDF link whose <inertial> is the vehicle's mass and inertia");
  t.add("urdf.rotor_prefix", &u.rotor_prefix, "rotor links are <prefix>0..<prefix>N-1");
}

}  // namespace edgefly::vehicle
