// Median RTT filter for delay compensation (see rtt_filter.hpp).
#include "edgefly/mpc/rtt_filter.hpp"

#include "edgefly/common/stats.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

namespace edgefly::mpc {

RttFilter::RttFilter(std::size_t window, std::size_t min_samples) : window_(window), min_samples_(min_samples) {
  if (window < 1 || window > kMaxWindow) throw std::invalid_argument("RttFilter: window must be in [1, 64]");
  if (min_samples < 1 || min_samples > window) throw std::invalid_argument("RttFilter: min_samples must be in [1, window]");
}

void RttFilter::add(double rtt_s) {
  if (!std::isfinite(rtt_s) || rtt_s < 0.0) return;
  ring_[next_] = rtt_s;
  next_ = (next_ + 1) % window_;
  count_ = std::min(count_ + 1, window_);
}

double RttFilter::estimate() const {
  if (count_ < min_samples_) return NAN;
  std::array<double, kMaxWindow> v = ring_;  // on the stack: no allocation
  return stats::percentile_in_place(v.data(), v.data() + count_, 0.5);
}

}  // namespace edgefly::mpc
