// A one-way wireless link in user space (the kernel here has no netem): per sample, decide whether
// it is lost and when it is delivered. Delay = base + random jitter from a chosen distribution, plus
// (rarely) a heavy-tailed spike (Pareto: WiFi retransmissions and contention); loss is independent
// (Bernoulli) plus bursts from a two-state Gilbert-Elliott chain; outages drop everything in a time
// window: one scheduled (fault injection) and random short ones (a renewal process shared by both
// directions: roaming, interference). docs/results.md states the realistic profile's values.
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
  // Heavy tail: with probability tail_pct a delivered sample is held an extra S ~ Pareto(tail_scale_ms,
  // tail_shape), truncated at tail_max_ms. P(S > x) = (scale / x)^shape; mean shape*scale/(shape-1).
  double tail_pct = 0.0;            // per-sample chance of a delay spike [%]
  double tail_scale_ms = 5.0;       // smallest spike (Pareto x_m) [ms]
  double tail_shape = 1.5;          // Pareto alpha; <= 2 has an infinite variance before the truncation
  double tail_max_ms = 200.0;       // longest spike [ms]
  bool preserve_order = true;       // never deliver a sample before an earlier one (WiFi rarely reorders)

  void bind(params::Table& t, const std::string& prefix);
};

/// Random short outages of the whole link: up-times are exponential with mean 60 / per_min seconds,
/// each outage lasts a time uniform in [min_s, max_s]. The share of time down is
/// E[D] / (60 / per_min + E[D]), E[D] = (min_s + max_s) / 2.
struct OutageParams {
  double per_min = 0.0;  // outages per minute of up-time; 0 = none
  double min_s = 0.05;   // shortest outage [s]
  double max_s = 0.3;    // longest outage [s]

  void bind(params::Table& t, const std::string& prefix);
};

/// The outage timeline of one seed, drawn lazily in time order: it depends on the seed and the
/// parameters only, not on when it is asked, so two directions built with one seed share it.
class OutageProcess {
 public:
  OutageProcess(const OutageParams& p, std::uint64_t seed);
  /// Whether t_s (seconds since start; asked in non-decreasing order, an earlier t is answered for the
  /// current window) falls in an outage.
  bool in_outage(double t_s);
  /// Outages that began at or before the latest t_s asked.
  std::uint64_t started() const { return started_; }

 private:
  void draw_after(double from_s);
  OutageParams p_;
  std::mt19937_64 rng_;
  double start_s_ = 0.0, end_s_ = 0.0;
  bool counted_ = false;
  std::uint64_t started_ = 0;
};

class LinkModel {
 public:
  /// outages: random outages (none when per_min is 0), drawn from outage_seed; give both directions
  /// of a link the same outage_seed so an outage cuts both.
  LinkModel(const DirectionParams& p, std::uint64_t seed, const OutageParams& outages = {},
            std::uint64_t outage_seed = 0);
  /// Given the arrival time (ns, monotonic) and time since emulator start, returns the delivery time
  /// or nullopt when the sample is lost.
  std::optional<TimeNs> schedule(TimeNs arrival_ns, double since_start_s);
  std::uint64_t lost() const { return lost_; }
  std::uint64_t passed() const { return passed_; }
  std::uint64_t lost_in_outage() const { return lost_outage_; }  // scheduled or random outage
  std::uint64_t lost_in_burst() const { return lost_burst_; }    // Gilbert-Elliott bad state
  std::uint64_t spikes() const { return spikes_; }               // delivered samples given a tail spike
  std::uint64_t outages_started() const { return outages_ ? outages_->started() : 0; }

 private:
  double draw_delay_ms();
  DirectionParams p_;
  std::mt19937_64 rng_;
  std::optional<OutageProcess> outages_;
  bool in_burst_ = false;
  TimeNs last_delivery_ns_ = 0;
  std::uint64_t lost_ = 0, passed_ = 0, lost_outage_ = 0, lost_burst_ = 0, spikes_ = 0;
};

}  // namespace edgefly::link_emulator
