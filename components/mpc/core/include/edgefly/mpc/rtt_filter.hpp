// The loop delay the edge MPC compensates, from the relay's measured RTTs (relay/loop_timing),
// part of the input gate (input_gate.hpp) of edgefly-mpc and edgefly-mpc-fleet alike:
// the median of the last `window` samples, used once `min_samples` arrived (until then the caller
// falls back to the odometry age). A median, not an EWMA seeded by the first sample: the first
// command (a cold-start solve) or a stall can have a 10x RTT; an estimate that large starts plans
// in the future, the relay rejects them ("coverage"), no new RTT arrives, and the estimate sticks.
#pragma once

#include <array>
#include <cstddef>

namespace edgefly::mpc {

class RttFilter {
 public:
  static constexpr std::size_t kMaxWindow = 64;
  /// window in [1, kMaxWindow], min_samples in [1, window].
  RttFilter(std::size_t window = 15, std::size_t min_samples = 5);
  /// A measured RTT [s]; non-finite or negative values are ignored.
  void add(double rtt_s);
  /// [s] the estimate, NaN until min_samples arrived.
  double estimate() const;
  std::size_t count() const { return count_; }

 private:
  std::array<double, kMaxWindow> ring_{};
  std::size_t window_, min_samples_, next_ = 0, count_ = 0;
};

}  // namespace edgefly::mpc
