// stats_json: the JSON shape of a Stats in summary.json (recorder, fleet); a figure over no sample is
// null beside its count of 0, never 0.
#include "edgefly/recorder/summary_json.hpp"

#include <gtest/gtest.h>

#include <limits>

namespace edgefly::recorder {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
using stats::summarize;

TEST(RecorderStatsJson, AFigureOverNoSampleIsNullBesideItsCount) {
  const nlohmann::json empty = stats_json(summarize({kNaN}));
  const nlohmann::json parsed = nlohmann::json::parse(empty.dump());  // as summary.json's readers see it
  EXPECT_EQ(parsed["count"], 0);
  EXPECT_EQ(parsed["nonfinite"], 1);
  for (const char* k : {"mean", "median", "p99", "max", "min", "rms"}) EXPECT_TRUE(parsed[k].is_null()) << k;
  const nlohmann::json full = nlohmann::json::parse(stats_json(summarize({2.0, 4.0})).dump());
  EXPECT_EQ(full["count"], 2);
  EXPECT_EQ(full["nonfinite"], 0);
  EXPECT_DOUBLE_EQ(full["mean"].get<double>(), 3.0);
  EXPECT_DOUBLE_EQ(full["max"].get<double>(), 4.0);
  EXPECT_FALSE(full["p99"].is_null());
}

}  // namespace
}  // namespace edgefly::recorder
