// Integration tests of edgefly-launch: run the real binary on launch files of small sh commands and
// check what a user sees (prefixed output, exit codes, named failures) and what must never happen
// (orphaned children). Every wait polls with a deadline; nothing sleeps to "let things settle".
#include <fcntl.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

constexpr milliseconds kWait{8000};  // generous for a loaded 2-core machine; passing runs take far less
constexpr milliseconds kPollStep{10};

// The launcher as a child of the test, its stdout+stderr collected through a pipe.
class LaunchRun {
 public:
  LaunchRun(const std::vector<std::string>& args, const fs::path& cwd) {
    int fds[2];
    EXPECT_EQ(::pipe2(fds, O_CLOEXEC), 0);
    std::vector<std::string> argv_s = {EDGEFLY_LAUNCH_BIN};
    argv_s.insert(argv_s.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& a : argv_s) argv.push_back(a.data());
    argv.push_back(nullptr);
    pid_ = ::fork();
    if (pid_ == 0) {
      ::dup2(fds[1], 1);
      ::dup2(fds[1], 2);
      if (::chdir(cwd.c_str()) != 0) ::_exit(126);
      ::execv(argv[0], argv.data());
      ::_exit(127);
    }
    ::close(fds[1]);
    fd_ = fds[0];
  }
  ~LaunchRun() {
    if (pid_ > 0 && !exit_code_) {
      ::kill(pid_, SIGKILL);
      int status = 0;
      ::waitpid(pid_, &status, 0);
    }
    if (fd_ >= 0) ::close(fd_);
  }
  LaunchRun(const LaunchRun&) = delete;
  LaunchRun& operator=(const LaunchRun&) = delete;

  pid_t pid() const { return pid_; }
  const std::string& output() const { return output_; }

  bool wait_for_output(const std::string& needle, milliseconds timeout = kWait) {
    const auto deadline = Clock::now() + timeout;
    while (output_.find(needle) == std::string::npos) {
      if (Clock::now() >= deadline || !pump(kPollStep)) return output_.find(needle) != std::string::npos;
    }
    return true;
  }

  /// Exit code (128+signal when killed), or nothing on timeout.
  std::optional<int> wait_exit(milliseconds timeout = kWait) {
    const auto deadline = Clock::now() + timeout;
    while (!exit_code_ && Clock::now() < deadline) {
      pump(kPollStep);
      int status = 0;
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        exit_code_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      }
    }
    while (exit_code_ && pump(milliseconds(0))) {
    }
    return exit_code_;
  }

 private:
  // Reads what arrives within `timeout`; false at EOF.
  bool pump(milliseconds timeout) {
    if (fd_ < 0) {
      std::this_thread::sleep_for(timeout);  // only paces the caller's deadline loop
      return false;
    }
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(timeout.count())) <= 0) return true;
    char buffer[4096];
    const ssize_t n = ::read(fd_, buffer, sizeof buffer);
    if (n <= 0) {
      ::close(fd_);
      fd_ = -1;
      return false;
    }
    output_.append(buffer, static_cast<std::size_t>(n));
    return true;
  }

  pid_t pid_ = -1;
  int fd_ = -1;
  std::string output_;
  std::optional<int> exit_code_;
};

// kill(pid, 0) probes without signalling; pid <= 0 would address groups, so it is refused.
bool process_gone(pid_t pid) { return pid > 0 && ::kill(pid, 0) == -1 && errno == ESRCH; }

bool wait_gone(pid_t pid, milliseconds timeout = kWait) {
  const auto deadline = Clock::now() + timeout;
  while (!process_gone(pid)) {
    if (Clock::now() >= deadline) return false;
    std::this_thread::sleep_for(kPollStep);
  }
  return true;
}

std::string read_file(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class LaunchIntegration : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / ("edgefly_launch_it_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);
  }

  // Writes launch.yaml; "@" in the text stands for the test directory.
  fs::path write_launch(std::string yaml) {
    for (std::size_t at = yaml.find('@'); at != std::string::npos; at = yaml.find('@', at)) {
      yaml.replace(at, 1, dir_.string());
    }
    const auto path = dir_ / "launch.yaml";
    std::ofstream(path) << "run_dir: " << (dir_ / "run").string() << "\n" << yaml;
    return path;
  }

  /// The pid a child wrote to @/<name>.pid, waiting until it is there.
  pid_t read_pid(const std::string& name, milliseconds timeout = kWait) {
    const auto deadline = Clock::now() + timeout;
    do {
      std::ifstream in(dir_ / (name + ".pid"));
      pid_t pid = 0;
      if (in >> pid && pid > 0) return pid;
      std::this_thread::sleep_for(kPollStep);
    } while (Clock::now() < deadline);
    ADD_FAILURE() << "no pid in " << (dir_ / (name + ".pid"));
    return -1;
  }

  fs::path dir_;
};

TEST_F(LaunchIntegration, StartsInOrderPrefixesOutputWritesLogsAndStopsOnSigterm) {
  const auto file = write_launch(R"(
processes:
  - name: alpha
    command: [sh, -c, 'echo $$ > @/alpha.pid; echo hello from alpha; echo ready now; exec sleep 30']
    ready: {log_contains: ready now}
  - name: b
    command: [sh, -c, 'echo $$ > @/b.pid; echo b-started; echo "err line" >&2; sleep 30; echo never']
    after: [alpha]
    ready: {delay_s: 0.2}
)");
  LaunchRun run({file.string()}, dir_);
  ASSERT_TRUE(run.wait_for_output("all 2 processes ready")) << run.output();
  const pid_t alpha = read_pid("alpha");
  const pid_t b = read_pid("b");
  ASSERT_GT(alpha, 0);
  ASSERT_GT(b, 0);

  const std::string& out = run.output();
  // Names padded to the widest ("launch", 6): the '|' columns line up.
  EXPECT_NE(out.find("\nalpha  | hello from alpha\n"), std::string::npos) << out;
  EXPECT_NE(out.find("\nb      | b-started\n"), std::string::npos) << out;
  EXPECT_NE(out.find("\nb      | err line\n"), std::string::npos) << out;  // stderr is captured too
  // b waits for alpha's readiness line.
  EXPECT_LT(out.find("alpha is ready"), out.find("started b")) << out;
  EXPECT_NE(out.find("b is ready (waited 0.2 s"), std::string::npos) << out;

  ASSERT_EQ(::kill(run.pid(), SIGTERM), 0);
  const auto code = run.wait_exit();
  ASSERT_TRUE(code.has_value()) << run.output();
  EXPECT_EQ(*code, 0) << run.output();
  EXPECT_TRUE(process_gone(alpha));
  EXPECT_TRUE(process_gone(b));
  // Reverse start order: b before alpha.
  EXPECT_LT(run.output().find("b stopped"), run.output().find("alpha stopped")) << run.output();
  EXPECT_NE(run.output().find("stopped cleanly"), std::string::npos) << run.output();

  EXPECT_EQ(read_file(dir_ / "run" / "logs" / "alpha.log"), "hello from alpha\nready now\n");
  EXPECT_EQ(read_file(dir_ / "run" / "logs" / "b.log"), "b-started\nerr line\n");
  EXPECT_NE(read_file(dir_ / "run" / "logs" / "launch.log").find("alpha  | hello from alpha"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir_ / "run" / "launch.plan.txt"));
}

TEST_F(LaunchIntegration, UnexpectedExitFailsNamesTheProcessAndShowsItsTail) {
  const auto file = write_launch(R"(
processes:
  - name: steady
    command: [sh, -c, 'echo $$ > @/steady.pid; exec sleep 30']
  - name: flaky
    command: [sh, -c, 'echo loading model; echo about to fail; sleep 0.3; exit 1']
)");
  LaunchRun run({"--file", file.string()}, dir_);
  const auto code = run.wait_exit();
  ASSERT_TRUE(code.has_value()) << run.output();
  EXPECT_EQ(*code, 3) << run.output();
  const std::string& out = run.output();
  EXPECT_NE(out.find("FAILED: flaky exited with code 1 unexpectedly"), std::string::npos) << out;
  EXPECT_NE(out.find("last 2 lines of flaky"), std::string::npos) << out;
  EXPECT_NE(out.find("  about to fail"), std::string::npos) << out;
  EXPECT_NE(out.find("run FAILED (exit 3)"), std::string::npos) << out;
  const pid_t steady = read_pid("steady", milliseconds(0));
  ASSERT_GT(steady, 0);
  EXPECT_TRUE(process_gone(steady));
}

TEST_F(LaunchIntegration, DurationEndsTheRunWithExitZero) {
  const auto file = write_launch(R"(
processes:
  - name: service
    command: [sh, -c, 'echo $$ > @/service.pid; echo up; exec sleep 30']
    ready: {log_contains: up}
)");
  const auto t0 = Clock::now();
  LaunchRun run({file.string(), "--duration", "0.5"}, dir_);
  const auto code = run.wait_exit();
  const double elapsed_s = std::chrono::duration<double>(Clock::now() - t0).count();
  ASSERT_TRUE(code.has_value()) << run.output();
  EXPECT_EQ(*code, 0) << run.output();
  EXPECT_GE(elapsed_s, 0.5);
  EXPECT_LT(elapsed_s, 5.0);
  EXPECT_NE(run.output().find("duration of 0.5 s reached"), std::string::npos) << run.output();
  EXPECT_TRUE(process_gone(read_pid("service", milliseconds(0))));
}

TEST_F(LaunchIntegration, ReadinessTimeoutNamesTheProcessAndTheCheck) {
  const auto file = write_launch(R"(
processes:
  - name: silent
    command: [sh, -c, 'echo $$ > @/silent.pid; echo booting; exec sleep 30']
    ready: {log_contains: "Server is running"}
    ready_timeout_s: 0.5
  - name: dependent
    command: [sh, -c, 'touch @/dependent.started; exec sleep 30']
    after: [silent]
)");
  LaunchRun run({file.string()}, dir_);
  const auto code = run.wait_exit();
  ASSERT_TRUE(code.has_value()) << run.output();
  EXPECT_EQ(*code, 4) << run.output();
  EXPECT_NE(run.output().find("silent not ready after 0.5 s (ready check: no log line contained \"Server is running\")"),
            std::string::npos)
      << run.output();
  EXPECT_FALSE(fs::exists(dir_ / "dependent.started"));  // never started: its dependency never got ready
  EXPECT_TRUE(process_gone(read_pid("silent", milliseconds(0))));
}

TEST_F(LaunchIntegration, PrimaryExitZeroEndsTheRunSuccessfully) {
  const auto file = write_launch(R"(
processes:
  - name: background
    command: [sh, -c, 'echo $$ > @/background.pid; exec sleep 30']
  - name: recorder
    command: [sh, -c, 'echo recording; sleep 0.3; echo done']
    role: primary
)");
  LaunchRun run({file.string()}, dir_);
  const auto code = run.wait_exit();
  ASSERT_TRUE(code.has_value()) << run.output();
  EXPECT_EQ(*code, 0) << run.output();
  EXPECT_NE(run.output().find("primary process recorder finished with code 0"), std::string::npos) << run.output();
  EXPECT_TRUE(process_gone(read_pid("background", milliseconds(0))));
}

TEST_F(LaunchIntegration, StubbornProcessIsKilledAndGrandchildrenDoNotOutliveTheRun) {
  // `stubborn` ignores SIGINT/SIGTERM; `parent` leaves a background grandchild in its group, which
  // (as every `&` job of a non-interactive sh) ignores SIGINT, so only the group SIGKILL ends it.
  const auto file = write_launch(R"(
processes:
  - name: stubborn
    command: [sh, -c, 'trap "" INT TERM; echo $$ > @/stubborn.pid; while true; do sleep 0.05; done']
    stop_timeout_s: 0.3
  - name: parent
    command: [sh, -c, 'sleep 30 & echo $! > @/grandchild.pid; echo $$ > @/parent.pid; wait']
    stop_timeout_s: 0.3
)");
  LaunchRun run({file.string()}, dir_);
  ASSERT_TRUE(run.wait_for_output("all 2 processes ready")) << run.output();
  const pid_t stubborn = read_pid("stubborn");
  const pid_t parent = read_pid("parent");
  const pid_t grandchild = read_pid("grandchild");
  ASSERT_GT(stubborn, 0);
  ASSERT_GT(parent, 0);
  ASSERT_GT(grandchild, 0);
  ASSERT_EQ(::kill(run.pid(), SIGINT), 0);
  const auto code = run.wait_exit();
  ASSERT_TRUE(code.has_value()) << run.output();
  EXPECT_EQ(*code, 0) << run.output();
  EXPECT_NE(run.output().find("stubborn did not stop within 0.3 s of SIGINT; sending SIGKILL"), std::string::npos)
      << run.output();
  for (const pid_t pid : {stubborn, parent, grandchild}) EXPECT_TRUE(wait_gone(pid, milliseconds(2000))) << pid;
}

TEST_F(LaunchIntegration, SecondSignalKillsEverythingAtOnce) {
  const auto file = write_launch(R"(
processes:
  - name: stubborn
    command: [sh, -c, 'trap "" INT TERM; echo $$ > @/stubborn.pid; while true; do sleep 0.05; done']
    stop_timeout_s: 20
)");
  LaunchRun run({file.string()}, dir_);
  const pid_t stubborn = read_pid("stubborn");
  ASSERT_GT(stubborn, 0);
  ASSERT_EQ(::kill(run.pid(), SIGTERM), 0);
  ASSERT_TRUE(run.wait_for_output("stopping 1 process")) << run.output();
  ASSERT_EQ(::kill(run.pid(), SIGINT), 0);
  const auto code = run.wait_exit(milliseconds(4000));  // far below the 20 s stop timeout
  ASSERT_TRUE(code.has_value()) << run.output();
  EXPECT_EQ(*code, 0) << run.output();
  EXPECT_NE(run.output().find("second signal"), std::string::npos) << run.output();
  EXPECT_TRUE(process_gone(stubborn));
}

TEST_F(LaunchIntegration, OnFailureRestartsThenRecovers) {
  // First run crashes; the restart finds the marker and stays up: the run then ends by --duration.
  const auto file = write_launch(R"(
processes:
  - name: mpc
    command: [sh, -c, 'echo start >> @/starts; if [ -f @/marker ]; then echo ready; exec sleep 30; fi; touch @/marker; echo crash; exit 2']
    ready: {log_contains: ready}
    restart: on-failure
    max_restarts: 2
    restart_delay_s: 0.1
)");
  LaunchRun run({file.string(), "--duration", "0.3"}, dir_);
  const auto code = run.wait_exit();
  ASSERT_TRUE(code.has_value()) << run.output();
  EXPECT_EQ(*code, 0) << run.output();
  EXPECT_EQ(read_file(dir_ / "starts"), "start\nstart\n");
  EXPECT_NE(run.output().find("mpc exited with code 2 after"), std::string::npos) << run.output();
  EXPECT_NE(run.output().find("restart 1 of 2"), std::string::npos) << run.output();
  EXPECT_NE(read_file(dir_ / "run" / "logs" / "mpc.log").find("--- edgefly-launch: restart 1 of 2 ---"),
            std::string::npos);
}

TEST_F(LaunchIntegration, OnFailureGivesUpAfterMaxRestarts) {
  const auto file = write_launch(R"(
processes:
  - name: mpc
    command: [sh, -c, 'echo start >> @/starts; exit 1']
    restart: on-failure
    max_restarts: 2
    restart_delay_s: 0.05
)");
  LaunchRun run({file.string()}, dir_);
  const auto code = run.wait_exit();
  ASSERT_TRUE(code.has_value()) << run.output();
  EXPECT_EQ(*code, 3) << run.output();
  EXPECT_EQ(read_file(dir_ / "starts"), "start\nstart\nstart\n");  // first run + 2 restarts
  EXPECT_NE(run.output().find("no restarts left of 2"), std::string::npos) << run.output();
}

TEST_F(LaunchIntegration, HttpReadiness) {
  if (!fs::exists("/usr/bin/python3")) GTEST_SKIP() << "needs python3 for a tiny HTTP server";
  // A free loopback port: bind port 0, read it back, release it for the server.
  const int s = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::bind(s, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  socklen_t len = sizeof addr;
  ::getsockname(s, reinterpret_cast<sockaddr*>(&addr), &len);
  const int port = ntohs(addr.sin_port);
  ::close(s);
  const auto file = write_launch(
      "processes:\n"
      "  - name: web\n"
      "    command: [python3, -m, http.server, --bind, 127.0.0.1, '" + std::to_string(port) + "']\n"
      "    cwd: @\n"
      "    ready: {http: 'http://127.0.0.1:" + std::to_string(port) + "/'}\n"
      "    ready_timeout_s: 5\n");
  LaunchRun run({file.string(), "--duration", "0.2"}, dir_);
  const auto code = run.wait_exit();
  ASSERT_TRUE(code.has_value()) << run.output();
  EXPECT_EQ(*code, 0) << run.output();
  EXPECT_NE(run.output().find("web is ready (GET http://127.0.0.1:" + std::to_string(port) + "/ answered"),
            std::string::npos)
      << run.output();
}

TEST_F(LaunchIntegration, DryRunPrintsResolvedCommandsAndStartsNothing) {
  const auto file = write_launch(R"(
env: {ROS_DISCOVERY_SERVER: "127.0.0.1:11811"}
processes:
  - name: marker
    command: [sh, -c, 'touch @/started', '${WHO}']
)");
  LaunchRun run({"--var", "WHO=pilot", file.string(), "--dry-run"}, dir_);  // --var must not eat the file
  const auto code = run.wait_exit();
  ASSERT_TRUE(code.has_value()) << run.output();
  EXPECT_EQ(*code, 0) << run.output();
  EXPECT_NE(run.output().find("sh -c 'touch " + dir_.string() + "/started' pilot"), std::string::npos) << run.output();
  EXPECT_NE(run.output().find("ROS_DISCOVERY_SERVER=127.0.0.1:11811"), std::string::npos) << run.output();
  EXPECT_FALSE(fs::exists(dir_ / "started"));
  EXPECT_FALSE(fs::exists(dir_ / "run"));
}

TEST_F(LaunchIntegration, BadFileAndMissingProgramExitTwoWithTheKey) {
  const auto bad = write_launch("processes:\n  - {name: a, command: [sh], ready_timeout_s: 0}\n");
  LaunchRun run({bad.string()}, dir_);
  ASSERT_EQ(run.wait_exit().value_or(-1), 2) << run.output();
  EXPECT_NE(run.output().find("processes[0] (a).ready_timeout_s: must be > 0"), std::string::npos) << run.output();

  const auto missing = write_launch("processes:\n  - {name: ghost, command: [edgefly-no-such-binary]}\n");
  LaunchRun run2({missing.string()}, dir_);
  ASSERT_EQ(run2.wait_exit().value_or(-1), 2) << run2.output();
  EXPECT_NE(run2.output().find("ghost.command: program 'edgefly-no-such-binary' not found"), std::string::npos)
      << run2.output();
}

}  // namespace
