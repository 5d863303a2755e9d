// The MPC node: DDS I/O around mpc::MpcCycle (the input gate, the controller and the message
// conversion, shared with every vehicle of edgefly-mpc-fleet). Odometry arrival triggers a solve
// (at most at rate_hz); the command carries the whole plan and the stamps of the paper's timing chain.
// Hot standby (docs/resilience.md): several replicas with distinct controller_id and
// ownership_strength publish on one command topic with EXCLUSIVE ownership; the relay plays the
// strongest live one. A replica is live while it writes: MANUAL_BY_TOPIC liveliness plus an offered
// DEADLINE (Fast DDS 2.9 never reports a killed AUTOMATIC writer when two share a topic).
#pragma once

#include "edgefly/common/app.hpp"
#include "edgefly/mpc/controller.hpp"
#include "edgefly/mpc/input_gate.hpp"

#include <memory>
#include <string>

namespace edgefly::mpc {

struct NodeConfig {
  Params mpc;                        // the controller (keys without prefix, see docs/mpc.md)
  GateParams gate;                   // the input gate: rate_hz, odometry checks, delay source (as the fleet's)
  std::string controller_id = "mpc-a";  // replica name carried in every command
  bool exclusive_ownership = false;  // hot standby: EXCLUSIVE ownership on the command topic
  int ownership_strength = 10;       // higher wins while alive
  double liveliness_lease_s = 0.05;  // MANUAL_BY_TOPIC lease of the command writer (hot standby)
  double command_deadline_s = 0.02;  // offered DEADLINE of the command writer (hot standby); must be
                                     // <= the relay's command_deadline_s or the two do not match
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
