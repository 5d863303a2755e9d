// How a fleet is laid out: which vehicles a process hosts (namespaces uav1, uav2, ... or a shard
// of them), and where each one flies: phase-shifted copies of one trajectory at separated
// altitudes. Shared by edgefly-mpc-fleet (namespaces only) and edgefly-fleet-sim (everything).
#pragma once

#include "edgefly/common/types.hpp"

#include <string>
#include <vector>

namespace edgefly::params {
class Table;
}

namespace edgefly::fleet {

/// Keys under "fleet." (the same names in both fleet executables).
struct LayoutParams {
  int vehicles = 4;                      // vehicles hosted by this process
  int first_vehicle = 1;                 // index of the first one: uav<first_vehicle> ... (shards: 1, 9, 17, ...)
  std::string namespace_prefix = "uav";  // namespace of vehicle k = prefix + k
  int fleet_size = 0;                    // vehicles in the whole fleet, for the phase spread; 0 = first_vehicle - 1 + vehicles
  double altitude_step_m = 0.25;         // [m] vehicle k flies at altitude_m + (k - 1) * step (sim only)
  bool phase_shift = true;               // spread trajectory phases evenly over the fleet (sim only)
};

/// Declares fleet.vehicles, fleet.first_vehicle, fleet.namespace_prefix; with sim_keys also
/// fleet.fleet_size, fleet.altitude_step_m, fleet.phase_shift.
void bind(params::Table& table, LayoutParams& p, bool sim_keys);

/// One vehicle of the layout.
struct VehicleSlot {
  int index = 1;             // 1-based fleet index
  std::string ns;            // "uav3"
  double altitude_offset_m;  // [m] added to the trajectory's altitude
  double phase_rad;          // [rad] rotation of the trajectory about its centre (world z)
};

/// The vehicles this process hosts, in index order. Throws std::invalid_argument naming the key
/// when the layout is impossible (e.g. fleet_size smaller than the last index).
std::vector<VehicleSlot> layout(const LayoutParams& p);

/// "uav" + 3 -> "uav3".
std::string vehicle_namespace(const std::string& prefix, int index);

/// Rotates a reference sample by phase_rad about the vertical axis through centre_xy_m: position,
/// velocity and acceleration; the yaw too when rotate_yaw (tangent heading), else it is kept.
void rotate_sample(ReferenceSample& s, const Eigen::Vector2d& centre_xy_m, double phase_rad, bool rotate_yaw);

/// The same rotation applied to a point [m] (z unchanged).
Eigen::Vector3d rotate_point(const Eigen::Vector3d& p_W, const Eigen::Vector2d& centre_xy_m, double phase_rad);

}  // namespace edgefly::fleet
