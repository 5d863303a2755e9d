// edgefly-fleet-sim: the robot side of N vehicles in one process. Per vehicle: the simulated
// multirotor (vehicle core: 1000 Hz RK4 + onboard attitude loop, advanced once per odometry
// period), its command relay (relay core: validation, plan playback, failsafe) and its reference
// (reference core: a phase-shifted copy of the trajectory at its own altitude). Odometry,
// reference, relay status and loop timing go out and MPC commands come in over real DDS on the
// vehicle's namespace, exactly as with the separate executables; only relay -> vehicle is a
// function call instead of rt/<ns>/command/roll_pitch_yawrate_thrust (published optionally).
// One simulation thread ticks the vehicles, staggered across the period so the edge sees an even
// load. At exit it writes <output_dir>/<ns>/summary.json (recorder-compatible) and fleet_sim.json.
#pragma once

#include "edgefly/command_relay/relay_params.hpp"
#include "edgefly/common/app.hpp"
#include "edgefly/fleet/layout.hpp"
#include "edgefly/fleet/scheduling.hpp"
#include "edgefly/reference_generator/reference_params.hpp"
#include "edgefly/state_publisher/vehicle_config.hpp"

#include <memory>
#include <string>

namespace edgefly::fleet {

/// The state publisher's defaults, with the URDF path as seen from components/fleet/config/.
inline vehicle::VehicleConfig fleet_vehicle_config() {
  vehicle::VehicleConfig c;
  c.urdf = "../../../bringup/urdf/firefly.urdf";
  return c;
}

struct FleetSimConfig {
  LayoutParams fleet;
  SchedParams sched;
  // vehicle (edgefly-state-publisher's keys: urdf, odometry_rate_hz, urdf.*, sim.*); the odometry
  // rate is also the relay's rate and the pacing of the simulation
  vehicle::VehicleConfig vehicle = fleet_vehicle_config();  // urdf relative to the config file
  // relay (edgefly-command-relay's core keys)
  relay::Params relay;
  double status_rate_hz = 10.0;
  // reference (edgefly-reference-generator's core keys)
  reference::Params trajectory;
  double reference_rate_hz = 100.0;
  double start_delay_s = 0.5;         // the trajectory clock starts this long after the relay first reaches NOMINAL
  // fleet-sim only
  bool stagger = true;                // spread the vehicles' ticks evenly over one period
  bool publish_attitude = false;      // also publish rt/<ns>/command/roll_pitch_yawrate_thrust
  bool publish_setpoint = false;      // also publish rt/<ns>/setpoint
  std::string output_dir;             // run folder ("" = no files)
  double settle_s = 1.0;              // "after ramp" statistics start this long after the ramp-in ends
  double stats_warmup_s = 1.0;        // timing statistics start this long after a vehicle's first command
  bool tracking_csv = true;           // <output_dir>/<ns>/tracking.csv
  void bind(params::Table& t);
};

class FleetSimNode {
 public:
  FleetSimNode(app::Context& ctx, const FleetSimConfig& config);
  ~FleetSimNode();
  void run();  // until shutdown; then writes the run folder

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace edgefly::fleet
