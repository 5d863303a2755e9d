// A one-way wireless link in user space (the kernel here has no netem): per sample, decide whether
// it is lost and when it is delivered. Delay = base + random jitter from a chosen distribution; loss
// is independent (Bernoulli) plus bursts from a two-state Gilbert-Elliott chain; scheduled outages
// drop everything in a time window (for fault injection).
#pragma once

#include "edgefly/common/params.hpp"
#include "edgefly/common/types.hpp"

#include <optional>
#include <random>
#include <string>

namespace edgefly::link_emulator {

struct DirectionParams {
  double delay_ms = 0.0;            // mean one-way delay added
  double jitter_ms = 0.0;           // spread: std-dev (normal/lognormal) or half-width (uniform)
  std::string distribution = "normal";  // constant | normal | uniform | lognormal
  double loss_pct = 0.0;            // independent loss probability
  double burst_enter_pct = 0.0;     // per-sample chance to enter a loss burst (Gilbert-Elliott)
  double burst_exit_pct = 50.0;     // per-sample chance to leave a burst
  double outage_start_s = -1.0;     // scheduled outage start, seconds after emulator start (<0 = none)
  double outage_duration_s = 0.0;   // scheduled outage length
  bool preserve_order = true;       // never deliver a sample before an earlier one (WiFi rarely reorders)

  void bind(params::Table& t, const std::string& prefix);
};

class LinkModel {
 public:
  LinkModel(const DirectionParams& p, std::uint64_t seed);
  /// Given the arrival time (ns, monotonic) and time since emulator start, returns the delivery time
  /// or nullopt when the sample is lost.
  std::optional<TimeNs> schedule(TimeNs arrival_ns, double since_start_s);
  std::uint64_t lost() const { return lost_; }
  std::uint64_t passed() const { return passed_; }

 private:
  double draw_delay_ms();
  DirectionParams p_;
  std::mt19937_64 rng_;
  bool in_burst_ = false;
  TimeNs last_delivery_ns_ = 0;
  std::uint64_t lost_ = 0, passed_ = 0;
};

}  // namespace edgefly::link_emulator
