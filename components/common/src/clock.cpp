#include "edgefly/common/clock.hpp"

#include <ctime>

namespace edgefly {
namespace {
TimeNs read(clockid_t id) {
  timespec ts{};
  clock_gettime(id, &ts);
  return static_cast<TimeNs>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}
}  // namespace

TimeNs now_wall_ns() { return read(CLOCK_REALTIME); }
TimeNs now_mono_ns() { return read(CLOCK_MONOTONIC); }

RateLoop::RateLoop(double rate_hz)
    : period_ns_(static_cast<TimeNs>(1e9 / rate_hz)), next_ns_(now_mono_ns() + period_ns_) {}

TimeNs RateLoop::wait() {
  const TimeNs now = now_mono_ns();
  if (now > next_ns_ + period_ns_) {  // fell more than a period behind: count it, re-base
    ++overruns_;
    next_ns_ = now;
  } else {
    timespec ts{static_cast<time_t>(next_ns_ / 1000000000LL), static_cast<long>(next_ns_ % 1000000000LL)};
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) != 0) {
    }
  }
  const TimeNs woke_for = next_ns_;
  next_ns_ += period_ns_;
  return woke_for;
}


}  // namespace edgefly
