// Per-cycle deadline accounting (see deadline_monitor.hpp).
#include "edgefly/fleet/deadline_monitor.hpp"

#include <stdexcept>

namespace edgefly::fleet {

DeadlineMonitor::DeadlineMonitor(TimeNs period_ns, std::size_t capacity) : period_ns_(period_ns), ring_(capacity) {
  if (period_ns <= 0) throw std::invalid_argument("DeadlineMonitor: period_ns must be > 0");
  if (capacity < 2) throw std::invalid_argument("DeadlineMonitor: capacity must be >= 2");
}

void DeadlineMonitor::classify(const Entry& e) {
  if (!e.counted) return;
  ++counts_.cycles;
  if (e.latency_ns < 0) ++counts_.missed;
  else if (e.latency_ns > period_ns_) ++counts_.late;
  else ++counts_.on_time;
}

void DeadlineMonitor::on_cycle(TimeNs odom_stamp_ns, bool counted) {
  if (size_ == ring_.size()) {
    classify(ring_[head_]);  // the oldest sits where the next one goes
    --size_;
  }
  ring_[head_] = Entry{odom_stamp_ns, -1, counted};
  head_ = (head_ + 1) % ring_.size();
  ++size_;
}

void DeadlineMonitor::on_command(TimeNs odom_stamp_ns, TimeNs receive_ns) {
  // Newest first: answers are almost always for one of the last few cycles.
  for (std::size_t i = 0; i < size_; ++i) {
    Entry& e = ring_[(head_ + ring_.size() - 1 - i) % ring_.size()];
    if (e.stamp_ns == odom_stamp_ns) {
      if (e.latency_ns < 0) e.latency_ns = receive_ns - odom_stamp_ns;
      return;
    }
    if (e.stamp_ns < odom_stamp_ns) return;  // stamps increase: not in the ring
  }
}

void DeadlineMonitor::finish(TimeNs now_ns) {
  for (std::size_t i = 0; i < size_; ++i) {
    const Entry& e = ring_[(head_ + ring_.size() - size_ + i) % ring_.size()];
    if (e.latency_ns >= 0 || now_ns - e.stamp_ns > period_ns_) classify(e);
  }
  size_ = 0;
}

}  // namespace edgefly::fleet
