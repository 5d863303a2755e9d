// params::Table: the one configuration schema behind every component.
#include "edgefly/common/params.hpp"

#include <gtest/gtest.h>

#include <fstream>

using edgefly::params::Table;

namespace {
struct Sample {
  double rate_hz = 100.0;
  int n = 10;
  bool on = true;
  std::string mode = "a";
  std::vector<double> w{1.0, 2.0, 3.0};
  void bind(Table& t) {
    t.add("loop.rate_hz", &rate_hz, "rate", 1.0, 1000.0);
    t.add("loop.n", &n, "count", 1, 400);
    t.add("on", &on, "switch");
    t.add("mode", &mode, "mode", {"a", "b"});
    t.add("weights", &w, "weights", 3, 0.0, 10.0);
    t.rule([this]() -> std::optional<std::string> {
      if (mode == "b" && n > 100) return "loop.n: must be <= 100 with mode b";
      return std::nullopt;
    });
  }
};
}  // namespace

TEST(CommonParams, LoadsNestedYamlAndOverrides) {
  Sample s;
  Table t;
  s.bind(t);
  EXPECT_TRUE(t.load_yaml_string("loop: {rate_hz: 50, n: 7}\nmode: b\nweights: [1, 1, 1]\n").empty());
  EXPECT_TRUE(t.set("on=false").empty());
  EXPECT_DOUBLE_EQ(s.rate_hz, 50.0);
  EXPECT_EQ(s.n, 7);
  EXPECT_FALSE(s.on);
  EXPECT_EQ(s.mode, "b");
  EXPECT_TRUE(t.validate().empty());
}

TEST(CommonParams, ReportsEveryProblemAtOnceWithKeyValueAndRange) {
  Sample s;
  Table t;
  s.bind(t);
  const auto load = t.load_yaml_string("loop: {rate_hz: 5000, typo: 1}\nmode: c\nweights: [1, 2]\n");
  ASSERT_EQ(load.size(), 1u);
  EXPECT_NE(load[0].find("loop.typo: unknown key"), std::string::npos);
  const auto errors = t.validate();
  ASSERT_EQ(errors.size(), 3u);
  EXPECT_EQ(errors[0], "loop.rate_hz: 5000 is outside the allowed range [1, 1000]");
  EXPECT_NE(errors[1].find("mode: 'c' is not one of a, b"), std::string::npos);
  EXPECT_NE(errors[2].find("weights: has 2 values, needs 3"), std::string::npos);
}

TEST(CommonParams, CrossRulesRunOnceFieldsAreValid) {
  Sample s;
  Table t;
  s.bind(t);
  ASSERT_TRUE(t.load_yaml_string("mode: b\nloop: {n: 200}\n").empty());
  const auto errors = t.validate();
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0], "loop.n: must be <= 100 with mode b");
}

TEST(CommonParams, TypeErrorsNameTheKey) {
  Sample s;
  Table t;
  s.bind(t);
  const auto e = t.load_yaml_string("loop: {n: 2.5}\n");
  ASSERT_EQ(e.size(), 1u);
  EXPECT_NE(e[0].find("loop.n: expected integer"), std::string::npos) << e[0];
  EXPECT_FALSE(t.set("nokey=1").empty());
}

TEST(CommonParams, PrintedYamlLoadsBackToTheSameValues) {
  Sample a;
  Table ta;
  a.bind(ta);
  ASSERT_TRUE(ta.load_yaml_string("loop: {rate_hz: 42.5}\nmode: b\non: false\n").empty());
  Sample b;
  Table tb;
  b.bind(tb);
  ASSERT_TRUE(tb.load_yaml_string(ta.yaml()).empty()) << ta.yaml();
  EXPECT_DOUBLE_EQ(b.rate_hz, 42.5);
  EXPECT_EQ(b.mode, "b");
  EXPECT_FALSE(b.on);
  EXPECT_EQ(ta.yaml(), tb.yaml());
}

TEST(CommonParams, JsonSchemaCarriesRangesAndEnums) {
  Sample s;
  Table t;
  s.bind(t);
  const std::string js = t.json_schema();
  EXPECT_NE(js.find("\"minimum\": 1, \"maximum\": 1000"), std::string::npos) << js;
  EXPECT_NE(js.find("\"enum\": [\"a\", \"b\"]"), std::string::npos);
  EXPECT_NE(js.find("\"additionalProperties\": false"), std::string::npos);
}

// A profile on top of a base config (--config base --config profile): the later file overrides the
// keys it sets and keeps the rest; the overrides come last; an error names the file it is in.
TEST(CommonParams, LaterConfigFilesOverrideTheKeysTheySet) {
  const std::string dir = ::testing::TempDir();
  const std::string base = dir + "/edgefly_params_base.yaml", profile = dir + "/edgefly_params_profile.yaml",
                    bad = dir + "/edgefly_params_bad.yaml";
  std::ofstream(base) << "loop: {rate_hz: 50, n: 7}\nmode: a\n";
  std::ofstream(profile) << "# only what the profile changes\nloop: {n: 9}\n";
  std::ofstream(bad) << "loop: {m: 1}\n";
  Sample s;
  Table t;
  s.bind(t);
  t.load_or_throw(std::vector<std::string>{base, profile}, {"mode=b"});
  EXPECT_DOUBLE_EQ(s.rate_hz, 50.0);  // from the base
  EXPECT_EQ(s.n, 9);                  // the profile's
  EXPECT_EQ(s.mode, "b");             // the override's
  // Positive control: the base alone keeps its own n.
  Sample only;
  Table u;
  only.bind(u);
  u.load_or_throw(std::vector<std::string>{base}, {});
  EXPECT_EQ(only.n, 7);
  Sample e;
  Table v;
  e.bind(v);
  try {
    v.load_or_throw(std::vector<std::string>{base, bad}, {});
    ADD_FAILURE() << "an unknown key in the second file must be refused";
  } catch (const edgefly::params::ConfigError& err) {
    EXPECT_NE(std::string(err.what()).find(bad + ": loop.m: unknown key"), std::string::npos) << err.what();
  }
}
