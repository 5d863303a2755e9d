// Deadline accounting of one vehicle's loop on the robot side: every odometry sample published is
// a control cycle; it meets its deadline when a command solved from that very sample reaches the
// robot within one period of the sample's stamp. A cycle whose command came later is "late"; a
// cycle never answered (skipped by a busy MPC, lost) is "missed". Both are deadline misses.
// Single-threaded (the caller locks); fixed storage, no allocation after construction.
#pragma once

#include "edgefly/common/types.hpp"

#include <cstdint>
#include <vector>

namespace edgefly::fleet {

struct DeadlineCounts {
  std::uint64_t cycles = 0;    // classified cycles
  std::uint64_t on_time = 0;   // answered within one period
  std::uint64_t late = 0;      // answered, but later than one period
  std::uint64_t missed = 0;    // never answered
  std::uint64_t misses() const { return late + missed; }
  double miss_fraction() const { return cycles == 0 ? 0.0 : static_cast<double>(misses()) / static_cast<double>(cycles); }
};

class DeadlineMonitor {
 public:
  /// period_ns: the deadline (one control period); capacity: cycles remembered before one is
  /// classified for good (must exceed the longest answer delay that should still count as "late").
  explicit DeadlineMonitor(TimeNs period_ns, std::size_t capacity = 256);

  /// An odometry sample stamped odom_stamp_ns was published; counted = inside the measurement window.
  void on_cycle(TimeNs odom_stamp_ns, bool counted);
  /// A command solved from odom_stamp_ns arrived at receive_ns (robot clock). Only the first
  /// answer of a cycle counts; unknown stamps (too old, never published) are ignored.
  void on_command(TimeNs odom_stamp_ns, TimeNs receive_ns);
  /// End of the run at now_ns: classifies the cycles whose deadline has passed; the ones still
  /// inside their period are dropped (their outcome is unknown).
  void finish(TimeNs now_ns);

  const DeadlineCounts& counts() const { return counts_; }
  TimeNs period_ns() const { return period_ns_; }

 private:
  struct Entry {
    TimeNs stamp_ns = 0;
    TimeNs latency_ns = -1;  // -1 = not answered
    bool counted = false;
  };
  void classify(const Entry& e);

  TimeNs period_ns_;
  std::vector<Entry> ring_;
  std::size_t head_ = 0;   // next write position
  std::size_t size_ = 0;
  DeadlineCounts counts_;
};

}  // namespace edgefly::fleet
