// Eq. 3 split with a minimum-delay NTP offset filter. Integer nanoseconds throughout: the two
// clocks may differ by ~1e18 ns (sim time vs. realtime), which doubles could not subtract exactly.
#include "edgefly/command_relay/loop_timing.hpp"

#include <algorithm>

namespace edgefly::relay {
namespace {
double ms(TimeNs t_ns) { return static_cast<double>(t_ns) * 1e-6; }
}  // namespace

LoopTimingEstimator::LoopTimingEstimator(std::uint64_t own_host_id, int window, bool clocks_synchronized)
    : own_host_id_(own_host_id), window_(static_cast<std::size_t>(std::max(window, 1))), synchronized_(clocks_synchronized) {}

LoopTimingSample LoopTimingEstimator::on_command(const MpcCommand& cmd, TimeNs receive_ns) {
  LoopTimingSample s;
  on_command(cmd, receive_ns, s);
  return s;
}

void LoopTimingEstimator::on_command(const MpcCommand& cmd, TimeNs receive_ns, LoopTimingSample& s) {
  const TimeNs t1 = cmd.odom_stamp_ns, t2 = cmd.odom_receive_ns, t3 = cmd.send_ns, t4 = receive_ns;
  s.stamp_ns = receive_ns;
  s.controller_id = cmd.controller_id;  // capacity kept
  s.seq = cmd.seq;
  const TimeNs rtt = t4 - t1;
  const TimeNs exec = t3 - t2;
  s.rtt_ms = ms(rtt);
  s.t_exec_ms = ms(exec);
  s.solve_ms = ms(cmd.solve_end_ns - cmd.solve_start_ns);

  TimeNs offset = 0;
  s.offset_exact = false;
  if (synchronized_ || (own_host_id_ != 0 && cmd.edge_host_id == own_host_id_)) {
    s.offset_exact = true;
  } else {
    const TimeNs a = t2 - t1, b = t3 - t4;  // each = offset +- one travel time
    const Exchange ex{rtt - exec, a / 2 + b / 2 + (a % 2 + b % 2) / 2};
    Window& w = windows_[cmd.edge_host_id];
    if (w.ring.capacity() < window_) w.ring.reserve(window_);  // once per edge host
    if (w.ring.size() < window_) {
      w.ring.push_back(ex);
    } else {
      w.ring[w.next] = ex;
      w.next = (w.next + 1) % window_;
    }
    const auto best = std::min_element(w.ring.begin(), w.ring.end(),
                                       [](const Exchange& l, const Exchange& r) { return l.delta_ns < r.delta_ns; });
    offset = best->offset_ns;
  }
  s.clock_offset_ms = ms(offset);
  s.t_ttre_ms = ms((t2 - t1) - offset);
  s.t_tter_ms = ms((t4 - t3) + offset);
}

}  // namespace edgefly::relay
