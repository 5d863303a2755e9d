#include "edgefly/recorder/stats.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace edgefly::recorder {
namespace {

// Sorted finite values; the rank interpolation of percentile() over them.
double sorted_percentile(const std::vector<double>& v, double q) {
  if (v.empty()) return kNoValue;
  const double pos = q * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const auto hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (v[hi] - v[lo]) * (pos - static_cast<double>(lo));
}

std::vector<double> finite_sorted(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  std::sort(v.begin(), v.end());
  return v;
}

}  // namespace

double percentile(std::vector<double> values, double q) {
  if (!(q >= 0.0 && q <= 1.0))
    throw std::invalid_argument("percentile: q = " + std::to_string(q) + " is outside [0, 1] (0.5 = median, 0.99 = p99)");
  return sorted_percentile(finite_sorted(std::move(values)), q);
}

Stats summarize(const std::vector<double>& values) {
  Stats s;
  const std::vector<double> v = finite_sorted(values);
  s.count = v.size();
  s.nonfinite = values.size() - v.size();
  if (v.empty()) return s;
  double sum = 0.0, sq = 0.0;
  for (double x : v) {
    sum += x;
    sq += x * x;
  }
  const double n = static_cast<double>(v.size());
  s.mean = sum / n;
  s.rms = std::sqrt(sq / n);
  s.min = v.front();
  s.max = v.back();
  s.median = sorted_percentile(v, 0.5);
  s.p99 = sorted_percentile(v, 0.99);
  return s;
}

}  // namespace edgefly::recorder
