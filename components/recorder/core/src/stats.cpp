#include "edgefly/recorder/stats.hpp"

#include <algorithm>
#include <cmath>

namespace edgefly::recorder {

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const auto hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (v[hi] - v[lo]) * (pos - static_cast<double>(lo));
}

Stats summarize(const std::vector<double>& values) {
  Stats s;
  s.count = values.size();
  if (values.empty()) return s;
  double sum = 0.0, sq = 0.0;
  s.max = values.front();
  s.min = values.front();
  for (double v : values) {
    sum += v;
    sq += v * v;
    s.max = std::max(s.max, v);
    s.min = std::min(s.min, v);
  }
  s.mean = sum / static_cast<double>(values.size());
  s.rms = std::sqrt(sq / static_cast<double>(values.size()));
  s.median = percentile(values, 0.5);
  s.p99 = percentile(values, 0.99);
  return s;
}

}  // namespace edgefly::recorder
