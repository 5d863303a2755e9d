// Start order: dependencies first, otherwise file order; cycles are named.
#include <gtest/gtest.h>

#include "edgefly/launch/start_order.hpp"

namespace edgefly::launch {
namespace {

std::vector<ProcessSpec> graph(const std::vector<std::pair<std::string, std::vector<std::string>>>& edges) {
  std::vector<ProcessSpec> out;
  for (const auto& [name, after] : edges) {
    ProcessSpec p;
    p.name = name;
    p.after = after;
    p.command = {"true"};
    out.push_back(p);
  }
  return out;
}

std::vector<std::string> names(const std::vector<ProcessSpec>& ps, const std::vector<std::size_t>& order) {
  std::vector<std::string> out;
  for (const auto i : order) out.push_back(ps[i].name);
  return out;
}

TEST(LaunchStartOrder, FileOrderWithoutDependencies) {
  const auto ps = graph({{"c", {}}, {"a", {}}, {"b", {}}});
  EXPECT_EQ(names(ps, start_order(ps)), (std::vector<std::string>{"c", "a", "b"}));
}

TEST(LaunchStartOrder, DependenciesComeFirstAndTheRestKeepsFileOrder) {
  // The edgefly bring-up: everything after discovery, mpc after the state publisher.
  const auto ps = graph({{"recorder", {"mpc"}},
                         {"mpc", {"discovery", "state_publisher"}},
                         {"state_publisher", {"discovery"}},
                         {"discovery", {}},
                         {"relay", {"discovery"}}});
  EXPECT_EQ(names(ps, start_order(ps)),
            (std::vector<std::string>{"discovery", "state_publisher", "mpc", "recorder", "relay"}));
}

TEST(LaunchStartOrder, CycleIsNamed) {
  const auto ps = graph({{"a", {"c"}}, {"b", {"a"}}, {"c", {"b"}}, {"d", {}}});
  const auto cycle = find_cycle(ps);
  ASSERT_TRUE(cycle.has_value());
  EXPECT_EQ(*cycle, "a -> c -> b -> a");
  try {
    start_order(ps);
    FAIL() << "expected a cycle error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("a -> c -> b -> a"), std::string::npos) << e.what();
  }
}

TEST(LaunchStartOrder, SelfLoopIsACycle) {
  const auto ps = graph({{"a", {"a"}}});
  EXPECT_EQ(find_cycle(ps).value_or(""), "a -> a");
}

TEST(LaunchStartOrder, DiamondIsNotACycle) {
  const auto ps = graph({{"top", {"l", "r"}}, {"l", {"base"}}, {"r", {"base"}}, {"base", {}}});
  EXPECT_FALSE(find_cycle(ps).has_value());
  EXPECT_EQ(names(ps, start_order(ps)), (std::vector<std::string>{"base", "l", "r", "top"}));
}

TEST(LaunchStartOrder, UnknownDependencyIsNamed) {
  const auto ps = graph({{"a", {"ghost"}}});
  try {
    start_order(ps);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("ghost"), std::string::npos);
  }
}

}  // namespace
}  // namespace edgefly::launch
