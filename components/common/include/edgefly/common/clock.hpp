// Clocks and pacing. Stamps in messages use the wall clock (CLOCK_REALTIME, as ROS does) so that two
// hosts can be compared; pacing and timeouts use the monotonic clock, which never jumps.
#pragma once

#include "edgefly/common/host_id.hpp"
#include "edgefly/common/types.hpp"

#include <cstdint>

namespace edgefly {

TimeNs now_wall_ns();  // CLOCK_REALTIME
TimeNs now_mono_ns();  // CLOCK_MONOTONIC

/// Paces a loop at a fixed period on the monotonic clock (absolute deadlines, no drift). A tick that
/// starts later than one period after its deadline counts as an overrun and the schedule re-bases.
class RateLoop {
 public:
  explicit RateLoop(double rate_hz);
  /// Sleeps until the next deadline; returns the deadline (monotonic ns) it woke for.
  TimeNs wait();
  std::uint64_t overruns() const { return overruns_; }
  TimeNs period_ns() const { return period_ns_; }

 private:
  TimeNs period_ns_;
  TimeNs next_ns_;
  std::uint64_t overruns_ = 0;
};


}  // namespace edgefly
