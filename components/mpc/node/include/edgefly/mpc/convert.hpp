// The MPC's one conversion at the DDS boundary: a controller Result to the IDL MpcCommand and
// MpcDiagnostics. Used by edgefly-mpc and by the fleet's edgefly-mpc-fleet.
#pragma once

#include "edgefly/common/types.hpp"
#include "edgefly/mpc/controller.hpp"

#include <edgefly/msg/MpcCommand.h>
#include <edgefly/msg/MpcDiagnostics.h>

#include <cstdint>

namespace edgefly::mpc {

/// Robot/edge stamps of one solve (the timing chain of Eq. 3), wall clock ns.
struct SolveStamps {
  TimeNs odom = 0;         // odometry header stamp (robot clock)
  TimeNs receive = 0;      // odometry received on the edge
  TimeNs solve_start = 0;
  TimeNs solve_end = 0;
};

/// Counters of refused inputs, as carried in MpcDiagnostics.
struct InputRejections {
  std::uint64_t odom_nonfinite = 0, odom_stale = 0, odom_order = 0, reference = 0;
};

/// Fills everything of `m` that comes from the solve: seq, stamps, plan (resized in place: no
/// allocation once the plan length is reached), status, iterations, cost. Not the send stamp and
/// header (set_send_stamp, just before the write) nor controller_id / edge_host_id (set once).
void fill_command(const Result& r, std::uint64_t seq, const SolveStamps& stamps, edgefly::msg::MpcCommand& m);

/// The send stamp, also the header stamp.
void set_send_stamp(TimeNs send_ns, edgefly::msg::MpcCommand& m);

/// Fills the diagnostics of one solve (controller_id is set once by the caller).
void fill_diagnostics(const Result& r, std::uint64_t seq, TimeNs send_ns, int horizon_steps, std::uint64_t solves,
                      std::uint64_t solver_failures, const InputRejections& rejected,
                      edgefly::msg::MpcDiagnostics& d);

}  // namespace edgefly::mpc
