// The JSON shape of a Stats in summary.json and the other run files (one place for the field
// names). nlohmann writes NaN as null: a figure over no sample is null, beside its "count" of 0.
#pragma once

#include "edgefly/common/stats.hpp"

#include <nlohmann/json.hpp>

namespace edgefly::recorder {

/// {"count", "nonfinite", "mean", "median", "p99", "max", "min", "rms"} (null figures when count == 0).
inline nlohmann::json stats_json(const stats::Stats& s) {
  return {{"count", s.count}, {"nonfinite", s.nonfinite}, {"mean", s.mean}, {"median", s.median},
          {"p99", s.p99},     {"max", s.max},             {"min", s.min},   {"rms", s.rms}};
}

}  // namespace edgefly::recorder
