#include "edgefly/common/clock.hpp"

#include <cerrno>
#include <cmath>
#include <ctime>
#include <stdexcept>
#include <string>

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

PaceStep pace(TimeNs now_ns, TimeNs next_ns, TimeNs period_ns) {
  PaceStep s;
  if (now_ns > next_ns + period_ns) {  // fell more than a period behind: count it, re-base
    s.overrun = true;
    s.sleep_until_ns = now_ns;
    s.woke_for_ns = now_ns;
  } else {
    s.sleep_until_ns = next_ns;
    s.woke_for_ns = next_ns;
  }
  s.next_ns = s.woke_for_ns + period_ns;
  return s;
}

namespace {
TimeNs checked_period_ns(double rate_hz) {
  if (!(rate_hz > 0.0) || !std::isfinite(rate_hz) || rate_hz > 1e9)
    throw std::invalid_argument("RateLoop: rate " + std::to_string(rate_hz) + " Hz (must be > 0 and <= 1e9)");
  return static_cast<TimeNs>(1e9 / rate_hz);
}
}  // namespace

RateLoop::RateLoop(double rate_hz) : period_ns_(checked_period_ns(rate_hz)), next_ns_(now_mono_ns() + period_ns_) {}

TimeNs RateLoop::wait() {
  const TimeNs now = now_mono_ns();
  const PaceStep s = pace(now, next_ns_, period_ns_);
  if (s.overrun) ++overruns_;
  if (s.sleep_until_ns > now) {
    const timespec ts{static_cast<time_t>(s.sleep_until_ns / 1000000000LL),
                      static_cast<long>(s.sleep_until_ns % 1000000000LL)};
    // Absolute sleep: a signal (EINTR) resumes it with the same deadline; any other error would
    // repeat forever, so it ends the sleep instead.
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    }
  }
  next_ns_ = s.next_ns;
  return s.woke_for_ns;
}


}  // namespace edgefly
