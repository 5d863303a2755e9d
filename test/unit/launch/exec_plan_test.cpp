// Exec plans: PATH lookup with --bin-dir first, env layering, netns wrapping, missing programs named.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "edgefly/launch/exec_plan.hpp"

namespace edgefly::launch {
namespace {

namespace fs = std::filesystem;

class LaunchExecPlan : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() / ("edgefly_launch_plan_" + std::to_string(::getpid()));
    fs::create_directories(root_ / "bin1");
    fs::create_directories(root_ / "bin2");
    make_program(root_ / "bin1" / "tool");
    make_program(root_ / "bin2" / "tool");
    std::ofstream(root_ / "bin2" / "not_executable") << "data";
  }
  void TearDown() override { fs::remove_all(root_); }
  static void make_program(const fs::path& p) {
    std::ofstream(p) << "#!/bin/sh\n";
    ::chmod(p.c_str(), 0755);
  }
  fs::path root_;
};

TEST_F(LaunchExecPlan, FindExecutableFollowsPathOrder) {
  const std::string path = (root_ / "bin2").string() + ":" + (root_ / "bin1").string();
  EXPECT_EQ(find_executable("tool", path).value_or(""), (root_ / "bin2" / "tool").string());
  EXPECT_FALSE(find_executable("not_executable", path).has_value());
  EXPECT_FALSE(find_executable("nothing_here", path).has_value());
  EXPECT_EQ(find_executable((root_ / "bin1" / "tool").string(), "").value_or(""), (root_ / "bin1" / "tool").string());
  EXPECT_EQ(find_executable("bin1/tool", "", root_.string()).value_or(""), "bin1/tool");
}

TEST_F(LaunchExecPlan, BinDirWinsAndEnvIsLayered) {
  LaunchSpec spec;
  spec.run_dir = "runs/r";
  spec.env = {{"SHARED", "launch"}, {"OVERRIDDEN", "launch"}};
  ProcessSpec p;
  p.name = "mpc";
  p.command = {"tool", "--flag"};
  p.env = {{"OVERRIDDEN", "process"}};
  spec.processes = {p};
  PlanOptions options;
  options.bin_dirs = {(root_ / "bin1").string()};
  options.base_env = {{"PATH", (root_ / "bin2").string()}, {"HOME", "/home/u"}, {"SHARED", "base"}};

  const Plans plans = make_plans(spec, options);
  ASSERT_TRUE(plans.problems.empty());
  const ExecPlan& plan = plans.plans.at(0);
  EXPECT_EQ(plan.argv, (std::vector<std::string>{(root_ / "bin1" / "tool").string(), "--flag"}));
  EXPECT_EQ(plan.log_path, "runs/r/logs/mpc.log");
  auto has = [&](const std::string& kv) { return std::count(plan.envp.begin(), plan.envp.end(), kv) == 1; };
  EXPECT_TRUE(has("HOME=/home/u"));
  EXPECT_TRUE(has("SHARED=launch"));
  EXPECT_TRUE(has("OVERRIDDEN=process"));
  EXPECT_TRUE(has("EDGEFLY_RUN_DIR=runs/r"));
  EXPECT_TRUE(has("EDGEFLY_PROCESS_NAME=mpc"));
  EXPECT_TRUE(has("PATH=" + (root_ / "bin1").string() + ":" + (root_ / "bin2").string()));
  EXPECT_EQ(plan.added_env.count("HOME"), 0u);  // --dry-run shows only what the launch adds
}

TEST_F(LaunchExecPlan, NetnsWrapsWithIpAndMissingProgramIsNamed) {
  LaunchSpec spec;
  spec.run_dir = "r";
  ProcessSpec a;
  a.name = "edge_mpc";
  a.command = {"tool"};
  a.netns = "edge";
  ProcessSpec b;
  b.name = "ghost";
  b.command = {"no_such_program_xyz"};
  spec.processes = {a, b};
  make_program(root_ / "bin1" / "ip");  // hermetic: build images need not carry iproute2
  PlanOptions options;
  options.base_env = {{"PATH", (root_ / "bin1").string()}};
  const Plans plans = make_plans(spec, options);
  const auto& argv = plans.plans.at(0).argv;
  ASSERT_EQ(argv.size(), 5u);
  EXPECT_EQ(argv[0], (root_ / "bin1" / "ip").string());
  EXPECT_EQ(std::vector<std::string>(argv.begin() + 1, argv.end()),
            (std::vector<std::string>{"netns", "exec", "edge", (root_ / "bin1" / "tool").string()}));
  ASSERT_EQ(plans.problems.size(), 1u);
  EXPECT_NE(plans.problems[0].find("ghost.command"), std::string::npos);
  EXPECT_NE(plans.problems[0].find("no_such_program_xyz"), std::string::npos);
  EXPECT_NE(plans.problems[0].find("--bin-dir"), std::string::npos);
}

TEST(LaunchShellQuote, QuotesOnlyWhenNeeded) {
  EXPECT_EQ(shell_quote("127.0.0.1:11811"), "127.0.0.1:11811");
  EXPECT_EQ(shell_quote("a b"), "'a b'");
  EXPECT_EQ(shell_quote("it's"), "'it'\\''s'");
  EXPECT_EQ(shell_quote(""), "''");
  EXPECT_EQ(shell_quote("echo $$"), "'echo $$'");
}

TEST(LaunchDescribePlans, DryRunTextShowsOrderCommandsAndEnv) {
  LaunchSpec spec;
  spec.source = "l.yaml";
  spec.run_dir = "runs/x";
  ProcessSpec a;
  a.name = "discovery";
  a.command = {"/bin/echo", "Server is running"};
  a.ready = {ReadyCheck::Kind::kLogContains, "Server is running", 0.0};
  ProcessSpec b;
  b.name = "mpc";
  b.command = {"/bin/true"};
  b.after = {"discovery"};
  b.env = {{"ROS_DISCOVERY_SERVER", "127.0.0.1:11811"}};
  spec.processes = {b, a};
  const Plans plans = make_plans(spec, PlanOptions{});
  const std::string text = describe_plans(spec, plans, {1, 0});
  EXPECT_NE(text.find("start order: discovery mpc"), std::string::npos) << text;
  EXPECT_NE(text.find("command: /bin/echo 'Server is running'"), std::string::npos) << text;
  EXPECT_NE(text.find("ROS_DISCOVERY_SERVER=127.0.0.1:11811"), std::string::npos) << text;
  EXPECT_NE(text.find("after:   discovery"), std::string::npos) << text;
  EXPECT_NE(text.find("log:     runs/x/logs/mpc.log"), std::string::npos) << text;
  EXPECT_LT(text.find("[1] discovery"), text.find("[2] mpc")) << text;
}

}  // namespace
}  // namespace edgefly::launch
