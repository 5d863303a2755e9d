// metrics::Registry's Prometheus text exposition: what the resilience, security and Helm checks
// scrape. Counter, gauge and histogram lines, labels, cumulative buckets with +Inf, _sum/_count,
// escaping, number formatting, and one HELP/TYPE group per metric name.
#include "edgefly/common/metrics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace edgefly::metrics {
namespace {

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

std::size_t occurrences(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
  return n;
}

TEST(CommonMetrics, CounterAndGaugeLinesWithHelpTypeAndLabels) {
  Registry r({{"vehicle", "uav1"}, {"component", "relay"}});
  auto& c = r.counter("edgefly_relay_commands_accepted_total", "commands accepted");
  auto& g = r.gauge("edgefly_relay_state", "0 WAIT 1 NOMINAL", label("controller", "mpc-a"));
  c.inc();
  c.inc(41);
  g.set(2.0);
  EXPECT_EQ(c.value(), 42u);
  EXPECT_EQ(r.render(),
            "# HELP edgefly_relay_commands_accepted_total commands accepted\n"
            "# TYPE edgefly_relay_commands_accepted_total counter\n"
            "edgefly_relay_commands_accepted_total{vehicle=\"uav1\",component=\"relay\"} 42\n"
            "# HELP edgefly_relay_state 0 WAIT 1 NOMINAL\n"
            "# TYPE edgefly_relay_state gauge\n"
            "edgefly_relay_state{vehicle=\"uav1\",component=\"relay\",controller=\"mpc-a\"} 2\n");
}

TEST(CommonMetrics, NoLabelsMeansNoBraces) {
  Registry r;
  r.counter("a_total", "a").inc(3);
  r.histogram("h", "h", {1.0}).observe(0.5);
  const std::string text = r.render();
  EXPECT_NE(text.find("\na_total 3\n"), std::string::npos) << text;
  EXPECT_NE(text.find("\nh_bucket{le=\"1\"} 1\n"), std::string::npos) << text;
  EXPECT_NE(text.find("\nh_sum 0.5\n"), std::string::npos) << text;
  EXPECT_NE(text.find("\nh_count 1\n"), std::string::npos) << text;
  EXPECT_EQ(text.find("{}"), std::string::npos) << text;
}

TEST(CommonMetrics, HistogramBucketsAreCumulativeWithInfSumAndCount) {
  Registry r(std::vector<std::pair<std::string, std::string>>{{"vehicle", "uav1"}});
  auto& h = r.histogram("edgefly_relay_rtt_ms", "rtt", {1.0, 5.0, 10.0});
  for (double v : {0.5, 1.0, 3.0, 7.0, 100.0, -2.0}) h.observe(v);  // 1.0 is "le 1"; -2 is below every bound
  const auto l = lines(r.render());
  const std::vector<std::string> want{
      "# HELP edgefly_relay_rtt_ms rtt",
      "# TYPE edgefly_relay_rtt_ms histogram",
      "edgefly_relay_rtt_ms_bucket{vehicle=\"uav1\",le=\"1\"} 3",
      "edgefly_relay_rtt_ms_bucket{vehicle=\"uav1\",le=\"5\"} 4",
      "edgefly_relay_rtt_ms_bucket{vehicle=\"uav1\",le=\"10\"} 5",
      "edgefly_relay_rtt_ms_bucket{vehicle=\"uav1\",le=\"+Inf\"} 6",
      "edgefly_relay_rtt_ms_sum{vehicle=\"uav1\"} 109.5",
      "edgefly_relay_rtt_ms_count{vehicle=\"uav1\"} 6"};
  EXPECT_EQ(l, want);
}

TEST(CommonMetrics, AnEmptyHistogramHasZeroCountsNotMissingLines) {
  Registry r;
  r.histogram("h", "h", {0.25, 0.5});
  const auto l = lines(r.render());
  const std::vector<std::string> want{"# HELP h h", "# TYPE h histogram", "h_bucket{le=\"0.25\"} 0",
                                      "h_bucket{le=\"0.5\"} 0", "h_bucket{le=\"+Inf\"} 0", "h_sum 0", "h_count 0"};
  EXPECT_EQ(l, want);
}

TEST(CommonMetrics, HistogramRefusesNaNAndKeepsItsSum) {
  Registry r;
  auto& h = r.histogram("h", "h", {1.0});
  h.observe(0.25);
  h.observe(std::numeric_limits<double>::quiet_NaN());
  h.observe(std::numeric_limits<double>::infinity());  // a real, if absurd, observation: +Inf bucket
  EXPECT_EQ(h.nan_refused(), 1u);
  const std::string text = r.render();
  EXPECT_NE(text.find("h_bucket{le=\"1\"} 1\n"), std::string::npos) << text;
  EXPECT_NE(text.find("h_bucket{le=\"+Inf\"} 2\n"), std::string::npos) << text;
  EXPECT_NE(text.find("h_count 2\n"), std::string::npos) << text;
  EXPECT_NE(text.find("h_sum +Inf\n"), std::string::npos) << text;
}

TEST(CommonMetrics, HistogramBoundsMustIncreaseAndBeFinite) {
  EXPECT_THROW(Histogram({1.0, 1.0}), std::invalid_argument);
  EXPECT_THROW(Histogram({5.0, 1.0}), std::invalid_argument);
  EXPECT_THROW(Histogram({1.0, std::numeric_limits<double>::infinity()}), std::invalid_argument);
  EXPECT_THROW(Histogram({std::numeric_limits<double>::quiet_NaN()}), std::invalid_argument);
  EXPECT_NO_THROW(Histogram({}));  // only +Inf: a plain count and sum
  EXPECT_NO_THROW(Histogram({-1.0, 0.0, 1e-3}));
}

TEST(CommonMetrics, ValuesKeepEveryDigitAndSpellNaNAndInfAsPrometheusDoes) {
  EXPECT_EQ(format_value(2.0), "2");
  EXPECT_EQ(format_value(0.1), "0.1");
  EXPECT_EQ(format_value(1234567.891), "1234567.891");  // the stream default wrote 1.23457e+06
  EXPECT_EQ(format_value(1e-7), "1e-07");
  EXPECT_EQ(format_value(-3.5), "-3.5");
  EXPECT_EQ(format_value(std::numeric_limits<double>::quiet_NaN()), "NaN");
  EXPECT_EQ(format_value(std::numeric_limits<double>::infinity()), "+Inf");
  EXPECT_EQ(format_value(-std::numeric_limits<double>::infinity()), "-Inf");
  for (double v : {0.1, 1.0 / 3.0, 123456.789012345, 9.80665e-12})
    EXPECT_EQ(std::stod(format_value(v)), v) << format_value(v);  // reads back exactly
  Registry r;
  auto& g = r.gauge("g", "g");
  g.set(86400.125);
  auto& h = r.histogram("h", "h", {2500000, 2500001});  // two bounds 6 digits could not tell apart
  h.observe(123456.75);
  const std::string text = r.render();
  EXPECT_NE(text.find("\ng 86400.125\n"), std::string::npos) << text;
  EXPECT_NE(text.find("le=\"2500000\""), std::string::npos) << text;
  EXPECT_NE(text.find("le=\"2500001\""), std::string::npos) << text;
  EXPECT_NE(text.find("\nh_sum 123456.75\n"), std::string::npos) << text;
}

TEST(CommonMetrics, LabelValuesAndHelpAreEscaped) {
  EXPECT_EQ(escape_label_value("plain"), "plain");
  EXPECT_EQ(escape_label_value("a\"b\\c\nd"), "a\\\"b\\\\c\\nd");
  EXPECT_EQ(label("controller", "mpc \"a\""), "controller=\"mpc \\\"a\\\"\"");
  Registry r(std::vector<std::pair<std::string, std::string>>{{"vehicle", "uav\"1"}});
  r.counter("c_total", "line one\nline two \\ end");
  const std::string text = r.render();
  EXPECT_NE(text.find("# HELP c_total line one\\nline two \\\\ end\n"), std::string::npos) << text;
  EXPECT_NE(text.find("c_total{vehicle=\"uav\\\"1\"} 0\n"), std::string::npos) << text;
  EXPECT_EQ(lines(text).size(), 3u) << "a line feed in HELP must not start a new line";
}

TEST(CommonMetrics, OneNameIsOneGroupWhateverTheRegistrationOrder) {
  // The MPC fleet registers per vehicle and the link emulator per direction: a{v1} b{v1} a{v2} b{v2}.
  Registry r;
  for (const char* v : {"uav1", "uav2"}) {
    r.counter("edgefly_mpc_solves_total", "solves", label("vehicle", v)).inc();
    r.histogram("edgefly_mpc_exec_ms", "exec", {1.0}, label("vehicle", v)).observe(0.5);
  }
  const std::string text = r.render();
  EXPECT_EQ(occurrences(text, "# TYPE edgefly_mpc_solves_total counter\n"), 1u) << text;
  EXPECT_EQ(occurrences(text, "# HELP edgefly_mpc_solves_total"), 1u) << text;
  EXPECT_EQ(occurrences(text, "# TYPE edgefly_mpc_exec_ms histogram\n"), 1u) << text;
  EXPECT_EQ(occurrences(text, "edgefly_mpc_exec_ms_count{"), 2u) << text;
  // Every series of a name sits between its TYPE line and the next TYPE line.
  const auto l = lines(text);
  std::string family;
  for (const auto& line : l) {
    if (line.rfind("# TYPE ", 0) == 0) family = line.substr(7, line.find(' ', 7) - 7);
    if (line[0] == '#') continue;
    EXPECT_EQ(line.rfind(family, 0), 0u) << "'" << line << "' outside its group " << family << "\n" << text;
  }
  EXPECT_LT(text.find("edgefly_mpc_solves_total{vehicle=\"uav2\"}"), text.find("# TYPE edgefly_mpc_exec_ms"))
      << "names keep the order of their first registration";
}

TEST(CommonMetrics, OneNameHasOneType) {
  Registry r;
  r.counter("x", "x");
  EXPECT_THROW(r.gauge("x", "x"), std::logic_error);
  EXPECT_THROW(r.histogram("x", "x", {1.0}), std::logic_error);
  EXPECT_NO_THROW(r.counter("x", "x", label("k", "v")));  // the same type again: another series
}

}  // namespace
}  // namespace edgefly::metrics
