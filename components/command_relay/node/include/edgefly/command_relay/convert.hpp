// The relay's one conversion at the DDS boundary: the IDL MpcCommand to the relay core's domain
// struct. Used by edgefly-command-relay and by the fleet simulator's in-process relays.
#pragma once

#include "edgefly/command_relay/mpc_command.hpp"

#include <edgefly/msg/MpcCommand.h>

namespace edgefly::relay {

MpcCommand from_msg(const edgefly::msg::MpcCommand& m);

}  // namespace edgefly::relay
