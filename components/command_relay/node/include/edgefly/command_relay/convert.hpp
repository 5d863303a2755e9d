// The relay's conversions at the DDS boundary: the IDL MpcCommand to the relay core's domain
// struct, and a loop-timing sample to the IDL LoopTiming. Used by edgefly-command-relay and by the
// fleet simulator's in-process relays.
#pragma once

#include "edgefly/command_relay/loop_timing.hpp"
#include "edgefly/command_relay/mpc_command.hpp"

#include <edgefly/msg/LoopTiming.h>
#include <edgefly/msg/MpcCommand.h>

namespace edgefly::relay {

MpcCommand from_msg(const edgefly::msg::MpcCommand& m);

/// One timing sample, stamped now_ns (robot clock), into `m` (reused: no allocation per sample
/// once the controller id fits).
void to_msg(const LoopTimingSample& t, TimeNs now_ns, edgefly::msg::LoopTiming& m);

}  // namespace edgefly::relay
