// The MPC node: DDS I/O around mpc::Controller. Odometry arrival triggers a solve (at most at
// rate_hz); the command carries the whole plan and the stamps of the paper's timing chain.
// Hot standby (docs/resilience.md): several replicas with distinct controller_id and
// ownership_strength publish on one command topic with EXCLUSIVE ownership; the relay plays the
// strongest live one. A replica is live while it writes: MANUAL_BY_TOPIC liveliness plus an offered
// DEADLINE (Fast DDS 2.9 never reports a killed AUTOMATIC writer when two share a topic).
#pragma once

#include "edgefly/common/app.hpp"
#include "edgefly/mpc/controller.hpp"

#include <memory>
#include <string>

namespace edgefly::mpc {

struct NodeConfig {
  Params mpc;                        // the controller (keys without prefix, see docs/mpc.md)
  std::string controller_id = "mpc-a";  // replica name carried in every command
  double rate_hz = 100.0;            // max solve rate; solves are triggered by odometry arrival
  double max_odom_age_s = 0.5;       // edge clock - odometry stamp beyond this = stale (0 = off; needs
                                     // synchronised clocks across hosts)
  std::string delay_source = "feedback";  // feedback (relay's measured RTT), odom_age (one clock), fixed
  double fixed_delay_s = 0.0;        // with delay_source fixed
  bool exclusive_ownership = false;  // hot standby: EXCLUSIVE ownership on the command topic
  int ownership_strength = 10;       // higher wins while alive
  double liveliness_lease_s = 0.05;  // MANUAL_BY_TOPIC lease of the command writer (hot standby)
  double command_deadline_s = 0.02;  // offered DEADLINE of the command writer (hot standby); must be
                                     // <= the relay's command_deadline_s or the two do not match
  double max_odom_future_s = 0.5;    // odometry stamped this far ahead of the edge clock is rejected
                                     // (0 = off; like max_odom_age_s it needs clocks synchronised
                                     // to well within this)
  double odom_max_position_m = 1e4;  // |x|,|y|,|z| beyond this: implausible odometry, rejected
  double odom_max_speed_mps = 100.0; // |v_W| beyond this: implausible odometry, rejected
  double health_timeout_s = 1.0;     // unhealthy if inputs arrive but no solve for this long
  int diagnostics_every = 10;        // diagnostics on every K-th solve, and on every solve that is not
                                     // OK or after which an input was rejected (1 = every solve)
  bool solve_in_receive_thread = true;  // solve in the DDS callback that accepted the odometry (no
                                        // hand-off wake-up per cycle); false: on the node's own thread
  void bind(params::Table& t);
};

class MpcNode {
 public:
  MpcNode(app::Context& ctx, const NodeConfig& config);
  ~MpcNode();
  void run();  // until shutdown

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace edgefly::mpc
