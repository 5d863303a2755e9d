#include "edgefly/link_emulator/link_model.hpp"

#include <algorithm>
#include <cmath>

namespace edgefly::link_emulator {

void DirectionParams::bind(params::Table& t, const std::string& pre) {
  t.add(pre + ".delay_ms", &delay_ms, "mean one-way delay added [ms]", 0.0, 10000.0);
  t.add(pre + ".jitter_ms", &jitter_ms, "delay spread [ms]: std-dev (normal, lognormal) or half-width (uniform)", 0.0, 10000.0);
  t.add(pre + ".distribution", &distribution, "delay distribution", {"constant", "normal", "uniform", "lognormal"});
  t.add(pre + ".loss_pct", &loss_pct, "independent loss probability [%]", 0.0, 100.0);
  t.add(pre + ".burst_enter_pct", &burst_enter_pct, "per-sample chance to enter a loss burst [%]", 0.0, 100.0);
  t.add(pre + ".burst_exit_pct", &burst_exit_pct, "per-sample chance to leave a loss burst [%]", 0.0, 100.0);
  t.add(pre + ".outage_start_s", &outage_start_s, "scheduled outage start after emulator start [s]; < 0 = none", -1.0, 1e6);
  t.add(pre + ".outage_duration_s", &outage_duration_s, "scheduled outage length [s]", 0.0, 1e6);
  t.add(pre + ".tail_pct", &tail_pct, "per-sample chance of a heavy-tailed delay spike [%] (0 = none)", 0.0, 100.0);
  t.add(pre + ".tail_scale_ms", &tail_scale_ms, "smallest delay spike, the Pareto x_m [ms]", 0.001, 10000.0);
  t.add(pre + ".tail_shape", &tail_shape, "Pareto shape alpha of the spikes (P(S > x) = (x_m / x)^alpha)", 1.01, 20.0);
  t.add(pre + ".tail_max_ms", &tail_max_ms, "spikes are truncated at this [ms]", 0.001, 100000.0);
  t.add(pre + ".preserve_order", &preserve_order, "never deliver a sample before an earlier one");
  t.rule([this, pre]() -> std::optional<std::string> {
    if (burst_enter_pct > 0.0 && burst_exit_pct <= 0.0)
      return pre + ".burst_exit_pct: 0 with burst_enter_pct > 0 would lose everything forever (set it > 0)";
    return std::nullopt;
  });
  t.rule([this, pre]() -> std::optional<std::string> {
    if (tail_pct > 0.0 && tail_max_ms < tail_scale_ms)
      return pre + ".tail_max_ms: " + std::to_string(tail_max_ms) + " is below " + pre +
             ".tail_scale_ms " + std::to_string(tail_scale_ms) + " (the truncation must not cut below the smallest spike)";
    return std::nullopt;
  });
}

void OutageParams::bind(params::Table& t, const std::string& pre) {
  t.add(pre + ".per_min", &per_min, "random outages per minute of up-time (exponential up-times); 0 = none", 0.0, 6000.0);
  t.add(pre + ".min_s", &min_s, "shortest random outage [s]", 0.0, 3600.0);
  t.add(pre + ".max_s", &max_s, "longest random outage [s] (durations uniform in [min_s, max_s])", 0.0, 3600.0);
  t.rule([this, pre]() -> std::optional<std::string> {
    if (max_s < min_s)
      return pre + ".max_s: " + std::to_string(max_s) + " is below " + pre + ".min_s " + std::to_string(min_s) +
             " (set max_s >= min_s)";
    return std::nullopt;
  });
}

OutageProcess::OutageProcess(const OutageParams& p, std::uint64_t seed) : p_(p), rng_(seed) { draw_after(0.0); }

void OutageProcess::draw_after(double from_s) {
  const double mean_up_s = 60.0 / p_.per_min;
  start_s_ = from_s + std::exponential_distribution<double>(1.0 / mean_up_s)(rng_);
  end_s_ = start_s_ + std::uniform_real_distribution<double>(p_.min_s, p_.max_s)(rng_);
  counted_ = false;
}

bool OutageProcess::in_outage(double t_s) {
  while (t_s >= end_s_) {  // windows passed (also those no sample fell into) did happen
    if (!counted_) ++started_;
    draw_after(end_s_);
  }
  if (t_s < start_s_) return false;
  if (!counted_) {
    ++started_;
    counted_ = true;
  }
  return true;
}

LinkModel::LinkModel(const DirectionParams& p, std::uint64_t seed, const OutageParams& outages,
                     std::uint64_t outage_seed)
    : p_(p), rng_(seed) {
  if (outages.per_min > 0.0) outages_.emplace(outages, outage_seed);
}

double LinkModel::draw_delay_ms() {
  if (p_.jitter_ms <= 0.0 || p_.distribution == "constant") return p_.delay_ms;
  if (p_.distribution == "uniform")
    return std::uniform_real_distribution<double>(p_.delay_ms - p_.jitter_ms, p_.delay_ms + p_.jitter_ms)(rng_);
  if (p_.distribution == "lognormal" && p_.delay_ms > 0.0) {
    // Mean and std-dev of the delay itself -> parameters of the underlying normal.
    const double m = p_.delay_ms, s = p_.jitter_ms;
    const double sigma2 = std::log(1.0 + (s * s) / (m * m));
    return std::lognormal_distribution<double>(std::log(m) - 0.5 * sigma2, std::sqrt(sigma2))(rng_);
  }
  return std::normal_distribution<double>(p_.delay_ms, p_.jitter_ms)(rng_);
}

std::optional<TimeNs> LinkModel::schedule(TimeNs arrival_ns, double since_start_s) {
  std::uniform_real_distribution<double> u(0.0, 100.0);
  const bool scheduled_outage = p_.outage_start_s >= 0.0 && since_start_s >= p_.outage_start_s &&
                                since_start_s < p_.outage_start_s + p_.outage_duration_s;
  const bool random_outage = outages_ && outages_->in_outage(since_start_s);
  if (in_burst_) {
    if (u(rng_) < p_.burst_exit_pct) in_burst_ = false;
  } else if (p_.burst_enter_pct > 0.0 && u(rng_) < p_.burst_enter_pct) {
    in_burst_ = true;
  }
  if (scheduled_outage || random_outage || in_burst_ || (p_.loss_pct > 0.0 && u(rng_) < p_.loss_pct)) {
    ++lost_;
    if (scheduled_outage || random_outage) ++lost_outage_;
    else if (in_burst_) ++lost_burst_;
    return std::nullopt;
  }
  double d_ms = std::max(0.0, draw_delay_ms());
  if (p_.tail_pct > 0.0 && u(rng_) < p_.tail_pct) {
    // Pareto by inversion: x_m * U^(-1/alpha), U in (0, 1].
    const double v = 1.0 - std::uniform_real_distribution<double>(0.0, 1.0)(rng_);
    d_ms += std::min(p_.tail_max_ms, p_.tail_scale_ms * std::pow(v, -1.0 / p_.tail_shape));
    ++spikes_;
  }
  TimeNs deliver = arrival_ns + static_cast<TimeNs>(d_ms * 1e6);
  if (p_.preserve_order) deliver = std::max(deliver, last_delivery_ns_);
  last_delivery_ns_ = deliver;
  ++passed_;
  return deliver;
}

}  // namespace edgefly::link_emulator
