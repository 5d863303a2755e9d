// params::Table: the one configuration schema behind every component.
#include "edgefly/common/params.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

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
  const nlohmann::json js = nlohmann::json::parse(t.json_schema());
  EXPECT_EQ(js["$schema"], "http://json-schema.org/draft-07/schema#");
  EXPECT_EQ(js["type"], "object");
  EXPECT_EQ(js["additionalProperties"], false);
  const nlohmann::json& loop = js["properties"]["loop"];
  EXPECT_EQ(loop["additionalProperties"], false);
  EXPECT_EQ(loop["properties"]["rate_hz"]["type"], "number");
  EXPECT_DOUBLE_EQ(loop["properties"]["rate_hz"]["minimum"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(loop["properties"]["rate_hz"]["maximum"].get<double>(), 1000.0);
  EXPECT_EQ(loop["properties"]["n"]["type"], "integer");
  EXPECT_TRUE(loop["properties"]["n"]["minimum"].is_number_integer());  // 1, not 1.0, for an integer key
  EXPECT_EQ(loop["properties"]["n"]["maximum"], 400);
  EXPECT_EQ(js["properties"]["mode"]["enum"], nlohmann::json::array({"a", "b"}));
  EXPECT_EQ(js["properties"]["on"]["type"], "boolean");
  const nlohmann::json& w = js["properties"]["weights"];
  EXPECT_EQ(w["type"], "array");
  EXPECT_EQ(w["minItems"], 3);
  EXPECT_EQ(w["maxItems"], 3);
  EXPECT_DOUBLE_EQ(w["items"]["maximum"].get<double>(), 10.0);
  // A key without bounds carries none (add()'s defaults are "no bound", not a number).
  Table u;
  double free_value = 0.0;
  u.add("free", &free_value, "unbounded");
  const nlohmann::json ju = nlohmann::json::parse(u.json_schema());
  EXPECT_FALSE(ju["properties"]["free"].contains("minimum"));
  EXPECT_FALSE(ju["properties"]["free"].contains("maximum"));
}

// A help text or a string value with a newline, quotes and backslashes: the JSON schema (the Helm
// values schema's source) and the printed YAML (--print-config) are written by nlohmann and by
// yaml-cpp's emitter, so both parse back, with the same libraries, to exactly what was declared.
TEST(CommonParams, NewlinesQuotesAndBackslashesRoundTripThroughJsonAndYaml) {
  const std::string awkward = "first line\nsecond \"quoted\" 'single' C:\\path\\ \\n not a newline\t: # {x}";
  std::string text = awkward, plain = "plain";
  double gain = 0.5;
  std::vector<double> list{0.1, -2.0, 3e-9};
  Table t;
  t.add("meta.text", &text, awkward);
  t.add("meta.plain", &plain, "a \"mode\"\nwith choices", {"plain", awkward});
  t.add("gain", &gain, "help\\with\\backslashes\r\n", 0.0, 1.0);
  t.add("list", &list, "numbers", 3);

  nlohmann::json js;
  ASSERT_NO_THROW(js = nlohmann::json::parse(t.json_schema())) << t.json_schema();
  EXPECT_EQ(js["properties"]["meta"]["properties"]["text"]["description"], awkward);
  EXPECT_EQ(js["properties"]["meta"]["properties"]["plain"]["description"], "a \"mode\"\nwith choices");
  EXPECT_EQ(js["properties"]["meta"]["properties"]["plain"]["enum"][1], awkward);
  EXPECT_EQ(js["properties"]["gain"]["description"], "help\\with\\backslashes\r\n");

  const std::string yaml = t.yaml();
  YAML::Node doc;
  ASSERT_NO_THROW(doc = YAML::Load(yaml)) << yaml;
  EXPECT_EQ(doc["meta"]["text"].as<std::string>(), awkward) << yaml;
  EXPECT_EQ(doc["meta"]["plain"].as<std::string>(), "plain");
  EXPECT_DOUBLE_EQ(doc["gain"].as<double>(), 0.5);
  ASSERT_EQ(doc["list"].size(), 3u);
  EXPECT_DOUBLE_EQ(doc["list"][2].as<double>(), 3e-9);
  // And through the table's own loader: the same values, printed the same.
  std::string text_b, plain_b;
  double gain_b = 0.0;
  std::vector<double> list_b;
  Table tb;
  tb.add("meta.text", &text_b, awkward);
  tb.add("meta.plain", &plain_b, "a \"mode\"\nwith choices", {"plain", awkward});
  tb.add("gain", &gain_b, "help\\with\\backslashes\r\n", 0.0, 1.0);
  tb.add("list", &list_b, "numbers", 3);
  ASSERT_TRUE(tb.load_yaml_string(yaml).empty()) << yaml;
  EXPECT_EQ(text_b, awkward);
  EXPECT_EQ(list_b, list);
  EXPECT_EQ(tb.yaml(), yaml);
  // Positive control for the parse checks above: the hand-written escaping this replaced (quote and
  // backslash only) left the newline raw, which is not JSON.
  EXPECT_THROW(nlohmann::json::parse("{\"description\": \"first line\nsecond\"}"), nlohmann::json::parse_error);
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
