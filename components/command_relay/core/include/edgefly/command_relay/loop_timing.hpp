// The paper's timing chain (Eq. 3: T_rtt = T_ttre + T_exec + T_tter) for each accepted command.
// RTT and T_exec need no clock synchronisation (each is on one clock); splitting the two travel
// times needs the edge-minus-robot clock offset: exactly 0 on one host, else an NTP-style estimate.
#pragma once

#include "edgefly/command_relay/mpc_command.hpp"

#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

namespace edgefly::relay {

struct LoopTimingSample {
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

/// Per edge host, the offset theta = ((t2 - t1) + (t3 - t4)) / 2 of the sample with the smallest
/// network round trip delta = (t4 - t1) - (t3 - t2) among the last `window` samples (NTP's filter:
/// the least-delayed exchange has the least room for asymmetry). t1 odom stamp, t2 edge receive,
/// t3 edge send, t4 relay receive.
class LoopTimingEstimator {
 public:
  LoopTimingEstimator(std::uint64_t own_host_id, int window);

  /// The timing of one command received at receive_ns (robot clock).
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
  std::unordered_map<std::uint64_t, Window> windows_;  // by edge_host_id: each edge has its own clock
};

}  // namespace edgefly::relay
