#include "edgefly/mpc/convert.hpp"

#include "edgefly/common/convert.hpp"

namespace edgefly::mpc {

void fill_command(const Result& r, std::uint64_t seq, const SolveStamps& stamps, edgefly::msg::MpcCommand& m) {
  m.seq(seq);
  m.odom_stamp(convert::to_msg_time(stamps.odom));
  m.odom_receive_stamp(convert::to_msg_time(stamps.receive));
  m.solve_start_stamp(convert::to_msg_time(stamps.solve_start));
  m.solve_end_stamp(convert::to_msg_time(stamps.solve_end));
  m.plan_start_stamp(convert::to_msg_time(r.plan_start_ns));
  m.dt_s(r.dt_s);
  m.delay_compensation_s(r.delay_compensation_s);
  auto& plan = m.plan();
  plan.resize(r.plan.size());
  for (std::size_t k = 0; k < r.plan.size(); ++k) {
    plan[k].thrust_mps2(r.plan[k].thrust_mps2);
    plan[k].roll_rad(r.plan[k].roll_rad);
    plan[k].pitch_rad(r.plan[k].pitch_rad);
    plan[k].yaw_rate_rad_s(r.plan[k].yaw_rate_rad_s);
  }
  m.status(static_cast<std::uint8_t>(r.status));
  m.iterations(static_cast<std::uint16_t>(r.iterations));
  m.cost(r.cost);
}

void set_send_stamp(TimeNs send_ns, edgefly::msg::MpcCommand& m) {
  m.send_stamp(convert::to_msg_time(send_ns));
  m.header().stamp(m.send_stamp());
}

void fill_diagnostics(const Result& r, std::uint64_t seq, TimeNs send_ns, int horizon_steps, std::uint64_t solves,
                      std::uint64_t solver_failures, const InputRejections& rejected,
                      edgefly::msg::MpcDiagnostics& d) {
  d.header().stamp(convert::to_msg_time(send_ns));
  d.seq(seq);
  d.status(static_cast<std::uint8_t>(r.status));
  d.iterations(static_cast<std::uint16_t>(r.iterations));
  d.cost(r.cost);
  d.solve_time_us(r.solve_time_us);
  d.max_defect(r.max_defect);
  d.delay_compensation_s(r.delay_compensation_s);
  d.horizon_steps(static_cast<std::uint16_t>(horizon_steps));
  d.solves(solves);
  d.odom_rejected_nonfinite(rejected.odom_nonfinite);
  d.odom_rejected_stale(rejected.odom_stale);
  d.odom_rejected_order(rejected.odom_order);
  d.ref_rejected(rejected.reference);
  d.solver_failures(solver_failures);
}

}  // namespace edgefly::mpc
