// The paper's timing chain (Eq. 3: T_rtt = T_ttre + T_exec + T_tter) for each accepted command
// (LoopTimingSample, edgefly/common/loop_types.hpp: the domain side of the LoopTiming message).
// RTT and T_exec need no clock synchronisation (each is on one clock); splitting the two travel
// times needs the edge-minus-robot clock offset: exactly 0 on one host, else an NTP-style estimate.
#pragma once

#include "edgefly/common/loop_types.hpp"

#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

namespace edgefly::relay {

/// Per edge host, the offset theta = ((t2 - t1) + (t3 - t4)) / 2 of the sample with the smallest
/// network round trip delta = (t4 - t1) - (t3 - t2) among the last `window` samples (NTP's filter:
/// the least-delayed exchange has the least room for asymmetry). t1 odom stamp, t2 edge receive,
/// t3 edge send, t4 relay receive.
class LoopTimingEstimator {
 public:
  /// clocks_synchronized: the operator declares the two clocks synchronised (timing.clocks
  /// synchronized): every split is exact with offset 0, whatever the host.
  LoopTimingEstimator(std::uint64_t own_host_id, int window, bool clocks_synchronized = false);

  /// The timing of one command received at receive_ns (robot clock), into `out` (reused: no
  /// allocation once its controller id has the capacity).
  void on_command(const MpcCommand& cmd, TimeNs receive_ns, LoopTimingSample& out);
  /// The same, returned by value.
  LoopTimingSample on_command(const MpcCommand& cmd, TimeNs receive_ns);
  std::uint64_t own_host_id() const { return own_host_id_; }

 private:
  struct Exchange {
    TimeNs delta_ns = 0;  // network round trip, exec time removed
    TimeNs offset_ns = 0;
  };
  struct Window {
    std::vector<Exchange> ring;
    std::size_t next = 0;
  };
  std::uint64_t own_host_id_;
  std::size_t window_;
  bool synchronized_;
  std::unordered_map<std::uint64_t, Window> windows_;  // by edge_host_id: each edge has its own clock
};

}  // namespace edgefly::relay
