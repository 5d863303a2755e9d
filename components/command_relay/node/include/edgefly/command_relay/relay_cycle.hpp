// One relay at the message boundary: the per-cycle path of edgefly-command-relay and of every
// vehicle of edgefly-fleet-sim, written once. An MPC command message is converted into a reused
// domain struct and judged by the relay core; a command that was timed leaves its LoopTiming
// message; each tick leaves the attitude-thrust message; status() assembles RelayStatus. It owns
// no DDS entity (the executables own readers, writers and the lock) and allocates nothing per
// cycle (test/unit/command_relay/test_relay_cycle_no_alloc.cpp).
#pragma once

#include "edgefly/command_relay/relay.hpp"
#include "edgefly/common/loop_types.hpp"

#include <edgefly/msg/LoopTiming.h>
#include <edgefly/msg/MpcCommand.h>
#include <edgefly/msg/RelayStatus.h>
#include <mav_msgs/msg/RollPitchYawrateThrust.h>

#include <cstdint>

namespace edgefly::relay {

class RelayCycle {
 public:
  /// own_host_id: host_id() of this machine. Throws std::invalid_argument listing validate(params).
  RelayCycle(const Params& params, std::uint64_t own_host_id);

  /// Converts `m` into the reused command() and hands it to the relay at now_ns (robot clock).
  /// When the result is timed, timing_msg() holds its LoopTiming (the MPC's delay feedback).
  const CommandResult& on_command(const edgefly::msg::MpcCommand& m, TimeNs now_ns);
  /// The command the last on_command converted (for log lines).
  const MpcCommand& command() const { return cmd_; }
  const edgefly::msg::LoopTiming& timing_msg() const { return timing_msg_; }

  /// One control step at now_ns (Relay::tick), also converted into attitude_msg().
  const AttitudeThrustCommand& tick(TimeNs now_ns);
  const mav_msgs::msg::RollPitchYawrateThrust& attitude_msg() const { return att_msg_; }

  /// The relay's status at now_ns as the RelayStatus message (Relay::status + its conversion).
  const edgefly::msg::RelayStatus& status(TimeNs now_ns);
  const edgefly::msg::RelayStatus& status_msg() const { return status_msg_; }

  Relay& relay() { return relay_; }
  const Relay& relay() const { return relay_; }

 private:
  Relay relay_;
  MpcCommand cmd_;
  AttitudeThrustCommand att_;
  RelayStatusSample status_;
  edgefly::msg::LoopTiming timing_msg_;
  mav_msgs::msg::RollPitchYawrateThrust att_msg_;
  edgefly::msg::RelayStatus status_msg_;
};

}  // namespace edgefly::relay
