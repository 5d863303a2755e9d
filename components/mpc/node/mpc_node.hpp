// The MPC node: DDS I/O around mpc::Controller. Odometry arrival triggers a solve (at most at
// rate_hz); the command carries the whole plan and the stamps of the paper's timing chain.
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
  double health_timeout_s = 1.0;     // unhealthy if inputs arrive but no solve for this long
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
