// One relay's cycle at the message boundary (see relay_cycle.hpp).
#include "edgefly/command_relay/relay_cycle.hpp"

#include "edgefly/common/convert.hpp"

namespace edgefly::relay {

RelayCycle::RelayCycle(const Params& params, std::uint64_t own_host_id) : relay_(params, own_host_id) {
  // Storage sized once: a plan up to the validator's bound converts without allocating.
  cmd_.plan.reserve(static_cast<std::size_t>(params.validation.max_plan_steps));
}

const CommandResult& RelayCycle::on_command(const edgefly::msg::MpcCommand& m, TimeNs now_ns) {
  convert::from_msg(m, cmd_);
  const CommandResult& r = relay_.on_command(cmd_, now_ns);
  if (r.timed) convert::to_msg(r.timing, timing_msg_);
  return r;
}

const AttitudeThrustCommand& RelayCycle::tick(TimeNs now_ns) {
  att_ = relay_.tick(now_ns);
  convert::to_msg(att_, att_msg_);
  return att_;
}

const edgefly::msg::RelayStatus& RelayCycle::status(TimeNs now_ns) {
  relay_.status(now_ns, status_);
  convert::to_msg(status_, status_msg_);
  return status_msg_;
}

}  // namespace edgefly::relay
