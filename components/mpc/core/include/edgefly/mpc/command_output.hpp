// What one solve sends: a controller Result as the loop's MpcCommand and MpcDiagnostics domain
// structs (loop_types.hpp; their wire conversion is convert.hpp's). Shared by edgefly-mpc and
// edgefly-mpc-fleet through mpc_cycle.hpp. No allocation once the plan storage has its size.
#pragma once

#include "edgefly/common/loop_types.hpp"
#include "edgefly/mpc/controller.hpp"

#include <cstdint>

namespace edgefly::mpc {

/// Robot/edge stamps of one solve (the timing chain of Eq. 3), wall clock ns.
struct SolveStamps {
  TimeNs odom = 0;         // odometry header stamp (robot clock)
  TimeNs receive = 0;      // odometry received on the edge
  TimeNs solve_start = 0;
  TimeNs solve_end = 0;
};

/// Fills everything of `out` that comes from the solve: seq, stamps, plan (assigned in place),
/// status, iterations, cost. Not the send stamp (taken just before the write) nor controller_id /
/// edge_host_id (set once by the caller).
void fill_command(const Result& r, std::uint64_t seq, const SolveStamps& stamps, MpcCommand& out);

/// The diagnostics of one solve sent at send_ns, with the cumulative counters (controller_id and
/// backend are set once by the caller).
void fill_diagnostics(const Result& r, std::uint64_t seq, TimeNs send_ns, int horizon_steps, std::uint64_t solves,
                      std::uint64_t solver_failures, const OdomRejections& odom_rejected, std::uint64_t ref_rejected,
                      MpcDiagnosticsSample& out);

}  // namespace edgefly::mpc
