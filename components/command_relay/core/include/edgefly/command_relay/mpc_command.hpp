// Domain mirror of edgefly::msg::MpcCommand (idl/edgefly/msg/MpcCommand.idl): the edge MPC's plan
// and the stamps of the paper's timing chain (Eq. 3). Converted once at the node boundary.
#pragma once

#include "edgefly/common/types.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace edgefly::relay {

struct MpcCommand {
  std::string controller_id;         // replica name, e.g. "mpc-a"
  std::uint64_t seq = 0;             // +1 per command of this controller
  std::uint64_t edge_host_id = 0;    // hash of the edge host's boot id (local_host_id() there)
  TimeNs odom_stamp_ns = 0;          // robot clock: stamp of the odometry the plan was solved from
  TimeNs odom_receive_ns = 0;        // edge clock: odometry received (T_ttre ends)
  TimeNs solve_start_ns = 0;         // edge clock
  TimeNs solve_end_ns = 0;           // edge clock
  TimeNs send_ns = 0;                // edge clock: handed to DDS (T_tter starts)
  TimeNs plan_start_ns = 0;          // robot clock: plan[k] applies over [start + k dt, start + (k+1) dt)
  double dt_s = 0.01;                // [s] plan step spacing
  double delay_compensation_s = 0.0; // [s] how far the edge predicted the state ahead
  std::vector<PlanStep> plan;
  std::uint8_t status = 0;           // CommandStatus
  std::uint16_t iterations = 0;
  double cost = 0.0;                 // NaN means unknown (not a reason to reject)
};

}  // namespace edgefly::relay
