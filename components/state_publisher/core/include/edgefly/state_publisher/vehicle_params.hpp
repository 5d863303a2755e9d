// The physical description of a multirotor (mass, inertia, rotor layout, motor and aero constants),
// loaded from a URDF with an <edgefly_multirotor> extension element. It is the single source of
// the vehicle's numbers for the simulator and its onboard attitude controller; docs/vehicle.md
// describes the file format.
#pragma once

#include <Eigen/Core>

#include <stdexcept>
#include <string>
#include <vector>

namespace edgefly::vehicle {

/// Rotor storage has a fixed capacity so the integrator never allocates on its hot path;
/// 12 covers a coaxial hexacopter (the largest common airframe).
constexpr int kMaxRotors = 12;
using RotorVector = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxRotors, 1>;

/// A URDF that cannot describe a flyable vehicle; the message names the element/attribute, the
/// value and the fix.
class UrdfError : public std::runtime_error {
 public:
  explicit UrdfError(const std::string& what) : std::runtime_error(what) {}
};

struct RotorParams {
  std::string link_name;                            // URDF link, e.g. "rotor_0"
  Eigen::Vector3d p_B = Eigen::Vector3d::Zero();    // [m] rotor hub, body frame (FLU, origin at CoM)
  int spin = 1;                                     // +1 CCW seen from above (axis +z_B), -1 CW
};

struct VehicleParams {
  std::string name;                                  // URDF robot name
  double mass_kg = 0.0;
  Eigen::Matrix3d inertia_B_kgm2 = Eigen::Matrix3d::Zero();  // about the CoM, body axes
  std::vector<RotorParams> rotors;
  double motor_constant_n_s2 = 0.0;        // [N/(rad/s)^2]  thrust f = k_f w^2
  double moment_constant_m = 0.0;          // [m]            reaction yaw moment = k_m f
  double time_constant_up_s = 0.0;         // [s] first-order motor lag while speeding up
  double time_constant_down_s = 0.0;       // [s] ... while slowing down
  double max_rot_velocity_rad_s = 0.0;     // [rad/s]
  double rotor_drag_coefficient = 0.0;     // [N/((rad/s)(m/s))] in-plane rotor drag F = -|w| c v_perp (RotorS)
  Eigen::Vector3d body_drag_n_s_m = Eigen::Vector3d::Zero();  // [N/(m/s)] linear drag, body axes

  int rotor_count() const { return static_cast<int>(rotors.size()); }
  /// [N] thrust of all rotors at max_rot_velocity.
  double max_total_thrust_n() const;
  /// [rad/s] speed of every rotor that carries the weight in level hover (g in m/s^2).
  double hover_rotor_speed_rad_s(double gravity_mps2) const;
};

/// How rotors and the body are found in a URDF.
struct UrdfOptions {
  std::string base_link = "base_link";   // link whose <inertial> is the vehicle's mass and inertia
  std::string rotor_prefix = "rotor_";   // rotor links are <prefix><N>, N = 0..count-1
};

/// Every physical-sanity problem of `p` at once (empty = valid). Used by the loader and by tests
/// that build VehicleParams by hand.
std::vector<std::string> validate(const VehicleParams& p);

/// Loads and validates a URDF file; throws UrdfError (every problem, one a line).
VehicleParams load_urdf_file(const std::string& path, const UrdfOptions& options = {});
/// Same, from the XML text; `source` names it in messages.
VehicleParams load_urdf_string(const std::string& xml, const UrdfOptions& options = {},
                               const std::string& source = "<string>");

}  // namespace edgefly::vehicle
