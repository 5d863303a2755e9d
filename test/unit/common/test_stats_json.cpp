// stats::to_json: the JSON shape of a Stats in summary.json and the other run files (recorder, fleet,
// link emulator); a figure over no sample is null beside its count of 0, never 0.
#include "edgefly/common/stats_json.hpp"

#include <gtest/gtest.h>

#include <limits>

namespace edgefly::stats {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

TEST(StatsJson, AFigureOverNoSampleIsNullBesideItsCount) {
  const nlohmann::json empty = to_json(summarize({kNaN}));
  const nlohmann::json parsed = nlohmann::json::parse(empty.dump());  // as summary.json's readers see it
  EXPECT_EQ(parsed["count"], 0);
  EXPECT_EQ(parsed["nonfinite"], 1);
  for (const char* k : {"mean", "median", "p99", "max", "min", "rms"}) EXPECT_TRUE(parsed[k].is_null()) << k;
  const nlohmann::json full = nlohmann::json::parse(summary_json({2.0, 4.0}).dump());
  EXPECT_EQ(full["count"], 2);
  EXPECT_EQ(full["nonfinite"], 0);
  EXPECT_DOUBLE_EQ(full["mean"].get<double>(), 3.0);
  EXPECT_DOUBLE_EQ(full["max"].get<double>(), 4.0);
  EXPECT_FALSE(full["p99"].is_null());
}

}  // namespace
}  // namespace edgefly::stats
