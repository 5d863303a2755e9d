// Summary statistics of a sample series (latencies, errors): what every table in edgefly reports, and
// the one percentile implementation (recorder, fleet, link emulator, benchmarks, the MPC's RTT filter).
// Statistics of an empty set are NaN, never 0: a run that recorded nothing must not read as a
// perfect run. NaN/Inf inputs are skipped and counted (a missing leg of the timing chain, or a
// garbage sample off the wire, is not a value); `count` is the number of finite samples used, and
// every reader checks it (against a stated minimum) before it reads a figure.
#pragma once

#include <cstddef>
#include <limits>
#include <vector>

namespace edgefly::stats {

constexpr double kNoValue = std::numeric_limits<double>::quiet_NaN();

struct Stats {
  std::size_t count = 0;      // finite samples the figures are over
  std::size_t nonfinite = 0;  // NaN/Inf inputs skipped (not in count)
  double mean = kNoValue, median = kNoValue, p99 = kNoValue, max = kNoValue, min = kNoValue, rms = kNoValue;
};

/// Percentile of the finite values by linear interpolation between closest ranks; q in [0, 1]
/// (else std::invalid_argument). NaN when no value is finite.
double percentile(std::vector<double> values, double q);
/// The same percentile over [first, last), reordering that range in place and allocating nothing
/// (for hot paths that hold their samples in a fixed buffer, e.g. the MPC's RTT filter).
double percentile_in_place(double* first, double* last, double q);
/// count, nonfinite, and over the finite values mean, median, p99, max, min, rms (all NaN when count == 0).
Stats summarize(const std::vector<double>& values);

}  // namespace edgefly::stats
