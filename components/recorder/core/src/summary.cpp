#include "edgefly/recorder/summary.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace edgefly::recorder {

Tracking tracking_errors(const std::vector<std::pair<TimeNs, Eigen::Vector3d>>& odom,
                         const std::map<TimeNs, Eigen::Vector3d>& ref, TimeNs first_ref_ns, double settle_s,
                         TimeNs max_lead_ns) {
  Tracking out;
  out.points.reserve(odom.size());
  std::vector<double> all, settled;
  all.reserve(odom.size());
  const TimeNs settle_ns = s_to_ns(settle_s);
  for (const auto& [t, p] : odom) {
    const auto it = ref.lower_bound(t);
    if (it == ref.end() || it->first - t > max_lead_ns) continue;
    TrackingPoint pt;
    pt.t_ns = t;
    pt.p_W = p;
    pt.ref_W = it->second;
    pt.error_m = (it->second - p).norm();
    pt.after_settle = first_ref_ns != 0 && t - first_ref_ns >= settle_ns;
    all.push_back(pt.error_m);
    if (pt.after_settle) settled.push_back(pt.error_m);
    out.points.push_back(pt);
  }
  out.error_m = stats::summarize(all);
  out.error_after_settle_m = stats::summarize(settled);
  return out;
}

bool chain_complete(double t_ttre_ms, double t_exec_ms, double t_tter_ms, double rtt_ms) {
  return std::isfinite(t_ttre_ms) && std::isfinite(t_exec_ms) && std::isfinite(t_tter_ms) && std::isfinite(rtt_ms);
}

ChainStats chain_fraction(std::size_t commands, std::size_t complete) {
  if (complete > commands)
    throw std::invalid_argument("chain_fraction: " + std::to_string(complete) + " complete chains of " +
                                std::to_string(commands) + " commands");
  ChainStats c;
  c.commands = commands;
  c.complete = complete;
  if (commands > 0) c.fraction = static_cast<double>(complete) / static_cast<double>(commands);
  return c;
}

ChainStats chain_fraction(const std::set<CommandKey>& seen, const std::set<CommandKey>& complete) {
  std::size_t n = 0;
  for (const auto& c : seen) n += complete.count(c);
  return chain_fraction(seen.size(), n);
}

bool GapStats::add(double gap_ms) {
  if (!(gap_ms >= 0.0) || !std::isfinite(gap_ms)) return false;
  max_ms = intervals == 0 ? gap_ms : std::max(max_ms, gap_ms);
  ++intervals;
  return true;
}

GapStats max_gap(std::vector<TimeNs> stamps_ns) {
  std::sort(stamps_ns.begin(), stamps_ns.end());
  GapStats g;
  for (std::size_t i = 1; i < stamps_ns.size(); ++i) g.add(ns_to_s(stamps_ns[i] - stamps_ns[i - 1]) * 1e3);
  return g;
}

}  // namespace edgefly::recorder
