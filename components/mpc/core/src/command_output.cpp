// A solve's command and diagnostics (see command_output.hpp).
#include "edgefly/mpc/command_output.hpp"

namespace edgefly::mpc {

void fill_command(const Result& r, std::uint64_t seq, const SolveStamps& stamps, MpcCommand& out) {
  out.seq = seq;
  out.odom_stamp_ns = stamps.odom;
  out.odom_receive_ns = stamps.receive;
  out.solve_start_ns = stamps.solve_start;
  out.solve_end_ns = stamps.solve_end;
  out.plan_start_ns = r.plan_start_ns;
  out.dt_s = r.dt_s;
  out.delay_compensation_s = r.delay_compensation_s;
  out.plan.assign(r.plan.begin(), r.plan.end());  // capacity kept
  out.status = static_cast<std::uint8_t>(r.status);
  out.iterations = static_cast<std::uint16_t>(r.iterations);
  out.cost = r.cost;
}

void fill_diagnostics(const Result& r, std::uint64_t seq, TimeNs send_ns, int horizon_steps, std::uint64_t solves,
                      std::uint64_t solver_failures, const OdomRejections& odom_rejected, std::uint64_t ref_rejected,
                      MpcDiagnosticsSample& out) {
  out.stamp_ns = send_ns;
  out.seq = seq;
  out.status = static_cast<std::uint8_t>(r.status);
  out.iterations = static_cast<std::uint16_t>(r.iterations);
  out.cost = r.cost;
  out.solve_time_us = r.solve_time_us;
  out.max_defect = r.max_defect;
  out.delay_compensation_s = r.delay_compensation_s;
  out.horizon_steps = static_cast<std::uint16_t>(horizon_steps);
  out.solves = solves;
  out.odom_rejected = odom_rejected;
  out.ref_rejected = ref_rejected;
  out.solver_failures = solver_failures;
}

}  // namespace edgefly::mpc
