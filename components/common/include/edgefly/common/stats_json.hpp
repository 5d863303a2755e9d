// The JSON shape of a Stats in summary.json and every other run file (recorder, fleet, link
// emulator): one place for the field names. nlohmann writes NaN as null, so a figure over no sample
// is null beside its "count" of 0, never 0.
#pragma once

#include "edgefly/common/stats.hpp"

#include <nlohmann/json.hpp>

#include <vector>

namespace edgefly::stats {

/// {"count", "nonfinite", "mean", "median", "p99", "max", "min", "rms"} (null figures when count == 0).
inline nlohmann::json to_json(const Stats& s) {
  return {{"count", s.count}, {"nonfinite", s.nonfinite}, {"mean", s.mean}, {"median", s.median},
          {"p99", s.p99},     {"max", s.max},             {"min", s.min},   {"rms", s.rms}};
}

/// to_json(summarize(values)).
inline nlohmann::json summary_json(const std::vector<double>& values) { return to_json(summarize(values)); }

}  // namespace edgefly::stats
