// Launch-file parsing: the example from docs/launch.md parses to the expected spec, and every kind of
// mistake is reported with its key (all of them at once).
#include <gtest/gtest.h>

#include <csignal>

#include "edgefly/launch/launch_file.hpp"

namespace edgefly::launch {
namespace {

using Env = std::map<std::string, std::string>;

Variables test_vars() {
  Variables vars(Env{{"HOME", "/home/pilot"}});
  vars.set_default("RUN_NAME", "test-run");
  return vars;
}

std::vector<std::string> problems_of(const std::string& yaml) {
  try {
    parse_launch_yaml(yaml, "t.yaml", test_vars());
  } catch (const LaunchFileError& e) {
    return e.problems();
  }
  return {};
}

// True when some problem mentions every one of `parts`.
bool has_problem(const std::vector<std::string>& problems, const std::vector<std::string>& parts) {
  for (const auto& p : problems) {
    bool all = true;
    for (const auto& part : parts) all = all && p.find(part) != std::string::npos;
    if (all) return true;
  }
  return false;
}

std::string dump(const std::vector<std::string>& problems) {
  std::string out;
  for (const auto& p : problems) out += p + "\n";
  return out;
}

constexpr const char* kExample = R"(
vars: {UAV: uav1}
run_dir: runs/${RUN_NAME}
env: {ROS_DISCOVERY_SERVER: "127.0.0.1:11811"}
duration_s: 30
processes:
  - name: discovery
    command: [fastdds, discovery, -i, "0", -l, 127.0.0.1, -p, 11811]
    ready: {log_contains: "Server is running"}
    ready_timeout_s: 10
  - name: mpc
    command: [edgefly-mpc, --config, "bringup/${UAV}/mpc.yaml", --out, "${RUN_DIR}/mpc"]
    after: [discovery]
    env: {EDGEFLY_LOG: debug}
    netns: edge
    ready: {http: "http://127.0.0.1:9101/healthz"}
    restart: on-failure
    max_restarts: 2
    restart_delay_s: 0.5
    stop_signal: TERM
    stop_timeout_s: 3
  - name: recorder
    command: [edgefly-recorder]
    after: mpc
    role: primary
    ready: {delay_s: 0.5}
)";

TEST(LaunchFile, ExampleParsesToTheExpectedSpec) {
  const LaunchSpec spec = parse_launch_yaml(kExample, "example.yaml", test_vars());
  EXPECT_EQ(spec.run_dir, "runs/test-run");
  EXPECT_EQ(spec.env.at("ROS_DISCOVERY_SERVER"), "127.0.0.1:11811");
  ASSERT_TRUE(spec.duration_s.has_value());
  EXPECT_DOUBLE_EQ(*spec.duration_s, 30.0);
  ASSERT_EQ(spec.processes.size(), 3u);

  const auto& d = spec.processes[0];
  EXPECT_EQ(d.command, (std::vector<std::string>{"fastdds", "discovery", "-i", "0", "-l", "127.0.0.1", "-p", "11811"}));
  EXPECT_EQ(d.ready.kind, ReadyCheck::Kind::kLogContains);
  EXPECT_EQ(d.ready.text, "Server is running");
  EXPECT_EQ(d.role, Role::kService);
  EXPECT_EQ(d.stop_signal, SIGINT);
  EXPECT_DOUBLE_EQ(d.stop_timeout_s, 5.0);

  const auto& m = spec.processes[1];
  EXPECT_EQ(m.command[4], "runs/test-run/mpc");  // ${RUN_DIR} is the expanded run_dir
  EXPECT_EQ(m.command[2], "bringup/uav1/mpc.yaml");
  EXPECT_EQ(m.after, (std::vector<std::string>{"discovery"}));
  EXPECT_EQ(m.netns, "edge");
  EXPECT_EQ(m.env.at("EDGEFLY_LOG"), "debug");
  EXPECT_EQ(m.ready.kind, ReadyCheck::Kind::kHttp);
  EXPECT_EQ(m.restart, RestartPolicy::kOnFailure);
  EXPECT_EQ(m.max_restarts, 2);
  EXPECT_DOUBLE_EQ(m.restart_delay_s, 0.5);
  EXPECT_EQ(m.stop_signal, SIGTERM);
  EXPECT_DOUBLE_EQ(m.stop_timeout_s, 3.0);

  const auto& r = spec.processes[2];
  EXPECT_EQ(r.after, (std::vector<std::string>{"mpc"}));  // a single name is accepted
  EXPECT_EQ(r.role, Role::kPrimary);
  EXPECT_EQ(r.ready.kind, ReadyCheck::Kind::kDelay);
  EXPECT_DOUBLE_EQ(r.ready.delay_s, 0.5);
}

TEST(LaunchFile, VarOverridesFileDefaultAndEnvironment) {
  Variables vars(Env{{"UAV", "from-env"}});
  vars.set_default("RUN_NAME", "r");
  EXPECT_EQ(parse_launch_yaml(kExample, "x", vars).processes[1].command[2], "bringup/from-env/mpc.yaml");
  vars.set("UAV", "from-cli");
  EXPECT_EQ(parse_launch_yaml(kExample, "x", vars).processes[1].command[2], "bringup/from-cli/mpc.yaml");
}

TEST(LaunchFile, TopLevelTimeoutsAreDefaultsForEveryProcess) {
  const auto spec = parse_launch_yaml(R"(
stop_timeout_s: 1.5
ready_timeout_s: 2
processes:
  - {name: a, command: [x]}
  - {name: b, command: [x], stop_timeout_s: 7}
)",
                                      "t", test_vars());
  EXPECT_DOUBLE_EQ(spec.processes[0].stop_timeout_s, 1.5);
  EXPECT_DOUBLE_EQ(spec.processes[0].ready_timeout_s, 2.0);
  EXPECT_DOUBLE_EQ(spec.processes[1].stop_timeout_s, 7.0);
}

TEST(LaunchFile, EveryProblemIsReportedAtOnceWithItsKey) {
  const auto problems = problems_of(R"(
run_dri: x
processes:
  - name: a
    command: sh -c 'echo'
  - name: b
    command: [x]
    ready_timeout_s: -1
    ready: {log_contains: x, delay_s: 1}
    role: boss
    restart: always
    stop_signal: KILL
    colour: red
  - command: [x]
)");
  EXPECT_TRUE(has_problem(problems, {"run_dri", "unknown key"})) << dump(problems);
  EXPECT_TRUE(has_problem(problems, {"processes[0] (a).command", "list", "[sh, -c"})) << dump(problems);
  EXPECT_TRUE(has_problem(problems, {"processes[1] (b).ready_timeout_s", "> 0", "-1"})) << dump(problems);
  EXPECT_TRUE(has_problem(problems, {"(b).ready", "exactly one"})) << dump(problems);
  EXPECT_TRUE(has_problem(problems, {"(b).role", "boss"})) << dump(problems);
  EXPECT_TRUE(has_problem(problems, {"(b).restart", "always"})) << dump(problems);
  EXPECT_TRUE(has_problem(problems, {"(b).stop_signal", "KILL"})) << dump(problems);
  EXPECT_TRUE(has_problem(problems, {"(b).colour", "unknown key"})) << dump(problems);
  EXPECT_TRUE(has_problem(problems, {"processes[2].name", "required"})) << dump(problems);
  EXPECT_TRUE(has_problem(problems, {"line 8:", "ready_timeout_s"})) << dump(problems);
  EXPECT_EQ(problems.size(), 9u) << dump(problems);
}

TEST(LaunchFile, CrossProcessRules) {
  auto problems = problems_of(R"(
processes:
  - {name: a, command: [x], after: [b]}
  - {name: b, command: [x], after: [a]}
  - {name: a, command: [x]}
  - {name: c, command: [x], after: [ghost]}
)");
  EXPECT_TRUE(has_problem(problems, {"'a' is used twice"})) << dump(problems);
  EXPECT_TRUE(has_problem(problems, {"c.after", "ghost", "known: a, b, c"})) << dump(problems);
  EXPECT_TRUE(has_problem(problems, {"cycle", "a -> b -> a"})) << dump(problems);
}

TEST(LaunchFile, BadValuesAreNamed) {
  EXPECT_TRUE(has_problem(problems_of("processes:\n  - {name: 'a b', command: [x]}\n"), {".name", "letters"}));
  EXPECT_TRUE(has_problem(problems_of("processes:\n  - {name: launch, command: [x]}\n"), {"reserved"}));
  EXPECT_TRUE(has_problem(problems_of("processes:\n  - {name: a, command: []}\n"), {"(a).command", "program"}));
  EXPECT_TRUE(has_problem(problems_of("processes:\n  - {name: a, command: [x], ready: {http: 'https://h/'}}\n"),
                          {"(a).ready.http", "https"}));
  EXPECT_TRUE(has_problem(problems_of("processes:\n  - {name: a, command: [x], max_restarts: 2}\n"),
                          {"(a).max_restarts", "restart: on-failure"}));
  EXPECT_TRUE(has_problem(problems_of("processes:\n  - {name: a, command: [x], env: {'1X': v}}\n"),
                          {"(a).env.1X", "variable name"}));
  EXPECT_TRUE(has_problem(problems_of("processes:\n  - {name: a, command: [x, '${NOPE}']}\n"),
                          {"(a).command[1]", "${NOPE}"}));
  EXPECT_TRUE(has_problem(problems_of("processes: []\n"), {"processes", "non-empty"}));
  EXPECT_TRUE(has_problem(problems_of("duration_s: soon\nprocesses:\n  - {name: a, command: [x]}\n"),
                          {"duration_s", "number", "soon"}));
  EXPECT_TRUE(has_problem(problems_of("processes:\n  - {name: a, command: [x]\n"), {"YAML syntax"}));
}

TEST(LaunchFile, NumbersMayComeFromVariables) {
  Variables vars = test_vars();
  vars.set("DUR", "2.5");
  const auto spec = parse_launch_yaml("duration_s: ${DUR}\nprocesses:\n  - {name: a, command: [x]}\n", "t", vars);
  EXPECT_DOUBLE_EQ(spec.duration_s.value_or(0), 2.5);
}

TEST(LaunchFile, MissingFileIsAClearError) {
  try {
    load_launch_file("/nonexistent/launch.yaml", test_vars());
    FAIL();
  } catch (const LaunchFileError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/launch.yaml"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("cannot read"), std::string::npos);
  }
}

TEST(LaunchFile, HttpUrlParsing) {
  const auto u = parse_http_url("http://127.0.0.1:9101/healthz");
  ASSERT_TRUE(u);
  EXPECT_EQ(u->host, "127.0.0.1");
  EXPECT_EQ(u->port, 9101);
  EXPECT_EQ(u->path, "/healthz");
  const auto bare = parse_http_url("http://localhost");
  ASSERT_TRUE(bare);
  EXPECT_EQ(bare->port, 80);
  EXPECT_EQ(bare->path, "/");
  EXPECT_FALSE(parse_http_url("https://h/"));
  EXPECT_FALSE(parse_http_url("http://h:99999/"));
  EXPECT_FALSE(parse_http_url("http://:80/"));
  EXPECT_FALSE(parse_http_url("http://h:x/"));
}

}  // namespace
}  // namespace edgefly::launch
