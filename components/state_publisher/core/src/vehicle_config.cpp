// Keys, rate rule and URDF loading of a simulated vehicle (see vehicle_config.hpp).
#include "edgefly/state_publisher/vehicle_config.hpp"

#include "edgefly/common/params.hpp"

#include <optional>

namespace edgefly::vehicle {

void bind(params::Table& t, VehicleConfig& c) {
  t.add("urdf", &c.urdf, "vehicle description (URDF with the <edgefly_multirotor> element); relative to the config file");
  t.add("odometry_rate_hz", &c.odometry_rate_hz,
        "odometry publish rate, also the real-time pacing of the simulation (edgefly-fleet-sim: of every vehicle, "
        "and its relay's rate)",
        1.0, 1000.0);
  vehicle::bind(t, c.urdf_options);
  vehicle::bind(t, c.sim);
  t.rule([&c]() -> std::optional<std::string> {
    if (c.sim.rate_hz < c.odometry_rate_hz)
      return "sim.rate_hz: " + std::to_string(c.sim.rate_hz) + " is below odometry_rate_hz " +
             std::to_string(c.odometry_rate_hz) + " (the integrator must step at least once per odometry sample)";
    return std::nullopt;
  });
}

VehicleParams load_vehicle_params(const std::string& urdf_path, const UrdfOptions& options) {
  try {
    return load_urdf_file(urdf_path, options);
  } catch (const UrdfError& e) {
    throw params::ConfigError(std::string("urdf: ") + e.what());
  }
}

}  // namespace edgefly::vehicle
