// Domain mirrors of edgefly's own loop messages (idl/edgefly/msg): the MPC's command, its
// diagnostics, the relay's timing chain and status. Both ends of each message include these (the
// MPC fills a command, the relay reads it), so they live here, beside types.hpp; the IDL <-> domain
// conversion of every message, both directions, is in convert.hpp. SI units, no DDS.
#pragma once

#include "edgefly/common/types.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace edgefly {

/// edgefly::msg::MpcCommand: the edge MPC's plan and the stamps of the paper's timing chain (Eq. 3).
struct MpcCommand {
  std::string controller_id;         // replica name, e.g. "mpc-a"
  std::uint64_t seq = 0;             // +1 per command of this controller
  std::uint64_t edge_host_id = 0;    // hash of the edge host's boot id (host_id() there)
  TimeNs odom_stamp_ns = 0;          // robot clock: stamp of the odometry the plan was solved from
  TimeNs odom_receive_ns = 0;        // edge clock: odometry received (T_ttre ends)
  TimeNs solve_start_ns = 0;         // edge clock
  TimeNs solve_end_ns = 0;           // edge clock
  TimeNs send_ns = 0;                // edge clock: handed to DDS (T_tter starts); also the header stamp
  TimeNs plan_start_ns = 0;          // robot clock: plan[k] applies over [start + k dt, start + (k+1) dt)
  double dt_s = 0.01;                // [s] plan step spacing
  double delay_compensation_s = 0.0; // [s] how far the edge predicted the state ahead
  std::vector<PlanStep> plan;
  std::uint8_t status = 0;           // CommandStatus, as it came off the wire (may be out of range)
  std::uint16_t iterations = 0;
  double cost = 0.0;                 // NaN means unknown (not a reason to reject)
};

/// Odometry samples an MPC refused, by reason (the counters of MpcDiagnostics).
struct OdomRejections {
  std::uint64_t nonfinite = 0;  // NaN/Inf or a non-unit quaternion
  std::uint64_t range = 0;      // implausible position or speed
  std::uint64_t future = 0;     // stamped ahead of the edge clock
  std::uint64_t order = 0;      // stamp not newer than the last accepted
  std::uint64_t stale = 0;      // older than max_odom_age_s
  std::uint64_t total() const { return nonfinite + range + future + order + stale; }
};

/// edgefly::msg::MpcDiagnostics: one solve of one MPC instance, with its cumulative counters.
struct MpcDiagnosticsSample {
  TimeNs stamp_ns = 0;               // edge clock at publish
  std::string controller_id;
  std::string backend;               // "riccati" or "ceres"
  std::uint64_t seq = 0;             // sequence of the command this describes
  std::uint8_t status = 0;           // as MpcCommand.status
  std::uint16_t iterations = 0;
  double cost = 0.0;
  double solve_time_us = 0.0;
  double max_defect = 0.0;
  double delay_compensation_s = 0.0;
  std::uint16_t horizon_steps = 0;
  std::uint64_t solves = 0;
  OdomRejections odom_rejected;
  std::uint64_t ref_rejected = 0;
  std::uint64_t solver_failures = 0;
};

/// edgefly::msg::LoopTiming: the timing chain of one command, as the relay measured it.
struct LoopTimingSample {
  TimeNs stamp_ns = 0;           // robot clock: the command's arrival at the relay
  std::string controller_id;
  std::uint64_t seq = 0;
  double t_ttre_ms = 0.0;        // robot -> edge travel: odom stamp to edge receive
  double t_exec_ms = 0.0;        // edge receive to edge send (edge clock)
  double t_tter_ms = 0.0;        // edge -> robot travel: edge send to relay receive
  double rtt_ms = 0.0;           // relay receive - odom stamp (robot clock); = ttre + exec + tter
  double solve_ms = 0.0;         // solve_end - solve_start (edge clock), part of t_exec
  double clock_offset_ms = 0.0;  // edge clock minus robot clock used for the split
  bool offset_exact = false;     // same host: offset is exactly 0
};

/// edgefly::msg::RelayStatus: the relay's state and counters.
struct RelayStatusSample {
  TimeNs stamp_ns = 0;                   // robot clock
  RelayState state = RelayState::kWait;
  std::string active_controller;         // "" if none
  std::uint64_t state_changes = 0;
  std::uint64_t controller_switches = 0;
  std::uint64_t accepted = 0;
  std::uint64_t rejected_stale = 0;
  std::uint64_t rejected_order = 0;
  std::uint64_t rejected_nonfinite = 0;
  std::uint64_t rejected_range = 0;
  std::uint64_t rejected_coverage = 0;
  std::uint64_t odom_rejected = 0;
  double last_command_rtt_ms = 0.0;      // [ms] RTT of the newest accepted command; NaN before the first
  // What the vehicle flew (RelayStatus.applied*): the relay's output at its last tick, mass-normalised.
  PlanStep applied{0.0, 0.0, 0.0, 0.0};  // all 0 in WAIT / DISARMED
  bool applied_from_plan = false;        // a step of active_controller's plan (NOMINAL, COAST)
  std::uint64_t applied_seq = 0;         // sequence of that plan; else of the last accepted; 0 = none
};

}  // namespace edgefly
