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
  t.add(pre + ".preserve_order", &preserve_order, "never deliver a sample before an earlier one");
  t.rule([this, pre]() -> std::optional<std::string> {
    if (burst_enter_pct > 0.0 && burst_exit_pct <= 0.0)
      return pre + ".burst_exit_pct: 0 with burst_enter_pct > 0 would lose everything forever (set it > 0)";
    return std::nullopt;
  });
}

LinkModel::LinkModel(const DirectionParams& p, std::uint64_t seed) : p_(p), rng_(seed) {}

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
  const bool in_outage = p_.outage_start_s >= 0.0 && since_start_s >= p_.outage_start_s &&
                         since_start_s < p_.outage_start_s + p_.outage_duration_s;
  if (in_burst_) {
    if (u(rng_) < p_.burst_exit_pct) in_burst_ = false;
  } else if (p_.burst_enter_pct > 0.0 && u(rng_) < p_.burst_enter_pct) {
    in_burst_ = true;
  }
  if (in_outage || in_burst_ || (p_.loss_pct > 0.0 && u(rng_) < p_.loss_pct)) {
    ++lost_;
    return std::nullopt;
  }
  const double d_ms = std::max(0.0, draw_delay_ms());
  TimeNs deliver = arrival_ns + static_cast<TimeNs>(d_ms * 1e6);
  if (p_.preserve_order) deliver = std::max(deliver, last_delivery_ns_);
  last_delivery_ns_ = deliver;
  ++passed_;
  return deliver;
}

}  // namespace edgefly::link_emulator
