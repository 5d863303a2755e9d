// The relay node: DDS I/O around relay::RelayCycle (the relay core and its message conversions,
// shared with the fleet simulator). The robot-side end of the loop: takes the edge MPC's plans,
// validates them (stale, out of order, non-finite, out of range, not covering now), plays the
// buffered plan at the robot's current time, runs the failsafe (NOMINAL -> COAST -> FALLBACK -> LAND),
// and publishes mav_msgs/RollPitchYawrateThrust to the vehicle, the relay status and the paper's
// timing chain.
// Hot standby (docs/resilience.md): with exclusive_ownership the command reader requests a DEADLINE,
// so DDS hands ownership to the next-strongest replica when the playing one falls silent; the switch
// shows in RelayStatus.controller_switches and in /metrics (edgefly_relay_active_controller).
#pragma once

#include "edgefly/command_relay/relay.hpp"
#include "edgefly/common/app.hpp"

#include <memory>

namespace edgefly::relay {

struct NodeConfig {
  Params relay;                      // the relay core: validation, failsafe, playback (docs/running.md)
  double rate_hz = 100.0;            // output rate to the vehicle
  double status_rate_hz = 20.0;      // relay/status publish rate
  bool exclusive_ownership = false;  // hot standby: read the command topic with EXCLUSIVE ownership
  double command_deadline_s = 0.02;  // DEADLINE on the command reader with exclusive ownership (failover)
  double odom_max_position_m = 1e4;  // |x|,|y|,|z| beyond this: implausible odometry, not used by the hold
  double odom_max_speed_mps = 100.0; // |v_W| beyond this: implausible odometry
  double no_writer_warn_s = 5.0;     // warn when no MPC command writer has matched for this long
  void bind(params::Table& t);
};

class RelayNode {
 public:
  RelayNode(app::Context& ctx, const NodeConfig& config);
  ~RelayNode();
  RelayNode(const RelayNode&) = delete;
  RelayNode& operator=(const RelayNode&) = delete;

  /// One output cycle: the relay's tick at the current time, state and controller changes logged,
  /// metrics, the status (every status_rate_hz), the attitude command, the no-writer warning.
  void tick();
  /// tick() at rate_hz until shutdown.
  void run();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace edgefly::relay
