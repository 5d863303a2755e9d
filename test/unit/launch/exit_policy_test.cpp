// Exit decisions: primary 0 ends the run, on-failure restarts until max_restarts, services never exit.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <csignal>

#include "edgefly/launch/exit_policy.hpp"

namespace edgefly::launch {
namespace {

ExitStatus code(int c) { return ExitStatus{false, c, 0}; }
ExitStatus sig(int s) { return ExitStatus{true, 0, s}; }

TEST(LaunchExitPolicy, PrimaryExitZeroEndsTheRunNonZeroFails) {
  ProcessSpec p;
  p.role = Role::kPrimary;
  EXPECT_EQ(on_exit(p, code(0), 0), ExitAction::kEndRun);
  EXPECT_EQ(on_exit(p, code(2), 0), ExitAction::kFail);
  EXPECT_EQ(on_exit(p, sig(SIGSEGV), 0), ExitAction::kFail);
}

TEST(LaunchExitPolicy, ServiceExitIsAFailureEvenWithCodeZero) {
  ProcessSpec p;
  EXPECT_EQ(on_exit(p, code(0), 0), ExitAction::kFail);
  EXPECT_EQ(on_exit(p, code(1), 0), ExitAction::kFail);
}

TEST(LaunchExitPolicy, OnFailureRestartsUntilMaxRestarts) {
  ProcessSpec p;
  p.restart = RestartPolicy::kOnFailure;
  p.max_restarts = 2;
  EXPECT_EQ(on_exit(p, sig(SIGKILL), 0), ExitAction::kRestart);
  EXPECT_EQ(on_exit(p, code(1), 1), ExitAction::kRestart);
  EXPECT_EQ(on_exit(p, code(1), 2), ExitAction::kFail);
  p.role = Role::kPrimary;
  EXPECT_EQ(on_exit(p, code(0), 0), ExitAction::kEndRun);  // success is never "restarted"
}

TEST(LaunchExitPolicy, WaitStatusAndDescriptions) {
  // Build real wait statuses from children rather than hand-encoding the bits.
  const pid_t exits = fork();
  if (exits == 0) _exit(7);
  int status = 0;
  ASSERT_EQ(waitpid(exits, &status, 0), exits);
  EXPECT_EQ(describe(exit_status_from_wait(status)), "exited with code 7");

  const pid_t killed = fork();
  if (killed == 0) {
    raise(SIGKILL);
    _exit(0);
  }
  ASSERT_EQ(waitpid(killed, &status, 0), killed);
  const auto s = exit_status_from_wait(status);
  EXPECT_TRUE(s.signaled);
  EXPECT_FALSE(s.success());
  EXPECT_EQ(describe(s), "was killed by signal 9 (SIGKILL)");
  EXPECT_EQ(signal_name(SIGTERM), "SIGTERM");
  EXPECT_EQ(signal_name(42), "signal 42");
}

}  // namespace
}  // namespace edgefly::launch
