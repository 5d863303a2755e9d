// The configuration and construction of a simulated vehicle, shared by every executable that flies
// one (edgefly-state-publisher; edgefly-fleet-sim for each of its vehicles): the same keys, the
// same rate rule, the same URDF loading and the same error for a bad URDF.
#pragma once

#include "edgefly/state_publisher/vehicle.hpp"
#include "edgefly/state_publisher/vehicle_params.hpp"

#include <string>

namespace edgefly::params {
class Table;
}

namespace edgefly::vehicle {

struct VehicleConfig {
  std::string urdf = "../urdf/firefly.urdf";  // relative to the config file
  double odometry_rate_hz = 100.0;            // odometry rate = real-time pacing of the simulation
  UrdfOptions urdf_options;
  SimParams sim;
};

/// Declares urdf, odometry_rate_hz, urdf.*, sim.* (default = the field's value) and the rule that
/// the integrator steps at least once per odometry sample (sim.rate_hz >= odometry_rate_hz).
void bind(params::Table& table, VehicleConfig& c);

/// The vehicle's physics from the URDF at urdf_path (the config's urdf, resolved against the config
/// file by the caller). A URDF that cannot describe a flyable vehicle is a configuration error:
/// params::ConfigError "urdf: <path>: <every problem>", so the executable exits 2 naming the key.
VehicleParams load_vehicle_params(const std::string& urdf_path, const UrdfOptions& options);

}  // namespace edgefly::vehicle
