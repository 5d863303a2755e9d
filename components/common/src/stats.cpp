// Summary statistics and the one percentile implementation (see stats.hpp).
#include "edgefly/common/stats.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace edgefly::stats {
namespace {

void check_q(double q) {
  if (!(q >= 0.0 && q <= 1.0))
    throw std::invalid_argument("percentile: q = " + std::to_string(q) + " is outside [0, 1] (0.5 = median, 0.99 = p99)");
}

// Over n sorted finite values: the rank interpolation every percentile here uses.
double sorted_percentile(const double* v, std::size_t n, double q) {
  if (n == 0) return kNoValue;
  const double pos = q * static_cast<double>(n - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const auto hi = std::min(lo + 1, n - 1);
  return v[lo] + (v[hi] - v[lo]) * (pos - static_cast<double>(lo));
}

// Moves the finite values to the front of [first, last), sorted; returns their end.
double* finite_sorted(double* first, double* last) {
  double* end = std::remove_if(first, last, [](double x) { return !std::isfinite(x); });
  std::sort(first, end);
  return end;
}

}  // namespace

double percentile_in_place(double* first, double* last, double q) {
  check_q(q);
  double* end = finite_sorted(first, last);
  return sorted_percentile(first, static_cast<std::size_t>(end - first), q);
}

double percentile(std::vector<double> values, double q) {
  return percentile_in_place(values.data(), values.data() + values.size(), q);
}

Stats summarize(const std::vector<double>& values) {
  Stats s;
  std::vector<double> v = values;
  v.resize(static_cast<std::size_t>(finite_sorted(v.data(), v.data() + v.size()) - v.data()));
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
  s.median = sorted_percentile(v.data(), v.size(), 0.5);
  s.p99 = sorted_percentile(v.data(), v.size(), 0.99);
  return s;
}

}  // namespace edgefly::stats
