// Summary statistics of a sample series (latencies, errors): what every table in edgefly reports.
#pragma once

#include <cstddef>
#include <vector>

namespace edgefly::recorder {

struct Stats {
  std::size_t count = 0;
  double mean = 0.0, median = 0.0, p99 = 0.0, max = 0.0, min = 0.0, rms = 0.0;
};

/// Percentile by linear interpolation between closest ranks; q in [0, 1]. Empty -> 0.
double percentile(std::vector<double> values, double q);
Stats summarize(const std::vector<double>& values);

}  // namespace edgefly::recorder
