// Clocks and pacing. Stamps in messages use the wall clock (CLOCK_REALTIME, as ROS does) so that two
// hosts can be compared; pacing and timeouts use the monotonic clock, which never jumps.
#pragma once

#include "edgefly/common/host_id.hpp"
#include "edgefly/common/types.hpp"

#include <cstdint>

namespace edgefly {

TimeNs now_wall_ns();  // CLOCK_REALTIME
TimeNs now_mono_ns();  // CLOCK_MONOTONIC

/// One decision of RateLoop::wait() at monotonic time now_ns, for the pending deadline next_ns. At
/// most one period late, the tick stands for that deadline (sleeping until it when it is ahead; a
/// late tick runs at once and the schedule keeps its phase, so a short stall is caught up). More
/// than a period late, it is an overrun: the schedule re-bases on now and the missed ticks are
/// skipped, not run back to back.
struct PaceStep {
  TimeNs sleep_until_ns = 0;  // monotonic deadline to sleep to; <= now_ns: no sleep
  TimeNs woke_for_ns = 0;     // the deadline this tick stands for (what wait() returns)
  TimeNs next_ns = 0;         // the deadline after it
  bool overrun = false;
};
PaceStep pace(TimeNs now_ns, TimeNs next_ns, TimeNs period_ns);

/// Paces a loop at a fixed period on the monotonic clock (absolute deadlines, no drift). A tick that
/// starts later than one period after its deadline counts as an overrun and the schedule re-bases.
class RateLoop {
 public:
  /// rate_hz: finite, > 0 and at most 1e9 (std::invalid_argument otherwise).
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
