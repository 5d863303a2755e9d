#include "edgefly/command_relay/convert.hpp"

#include "edgefly/common/convert.hpp"

namespace edgefly::relay {

MpcCommand from_msg(const edgefly::msg::MpcCommand& m) {
  MpcCommand c;
  c.controller_id = m.controller_id();
  c.seq = m.seq();
  c.edge_host_id = m.edge_host_id();
  c.odom_stamp_ns = convert::from_msg_time(m.odom_stamp());
  c.odom_receive_ns = convert::from_msg_time(m.odom_receive_stamp());
  c.solve_start_ns = convert::from_msg_time(m.solve_start_stamp());
  c.solve_end_ns = convert::from_msg_time(m.solve_end_stamp());
  c.send_ns = convert::from_msg_time(m.send_stamp());
  c.plan_start_ns = convert::from_msg_time(m.plan_start_stamp());
  c.dt_s = m.dt_s();
  c.delay_compensation_s = m.delay_compensation_s();
  c.plan.resize(m.plan().size());
  for (std::size_t k = 0; k < m.plan().size(); ++k) {
    const auto& in = m.plan()[k];
    c.plan[k] = {in.thrust_mps2(), in.roll_rad(), in.pitch_rad(), in.yaw_rate_rad_s()};
  }
  c.status = m.status();
  c.iterations = m.iterations();
  c.cost = m.cost();
  return c;
}

void to_msg(const LoopTimingSample& t, TimeNs now_ns, edgefly::msg::LoopTiming& m) {
  m.header().stamp(convert::to_msg_time(now_ns));
  m.controller_id(t.controller_id);
  m.seq(t.seq);
  m.t_ttre_ms(t.t_ttre_ms);
  m.t_exec_ms(t.t_exec_ms);
  m.t_tter_ms(t.t_tter_ms);
  m.rtt_ms(t.rtt_ms);
  m.solve_ms(t.solve_ms);
  m.clock_offset_ms(t.clock_offset_ms);
  m.offset_exact(t.offset_exact);
}

}  // namespace edgefly::relay
