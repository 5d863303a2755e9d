// Exit decisions and exit-status text (see exit_policy.hpp).
#include "edgefly/launch/exit_policy.hpp"

#include <sys/wait.h>

#include <csignal>

namespace edgefly::launch {

ExitStatus exit_status_from_wait(int wait_status) {
  ExitStatus s;
  if (WIFSIGNALED(wait_status)) {
    s.signaled = true;
    s.signal = WTERMSIG(wait_status);
  } else if (WIFEXITED(wait_status)) {
    s.code = WEXITSTATUS(wait_status);
  }
  return s;
}

std::string signal_name(int signal) {
  switch (signal) {
    case SIGHUP: return "SIGHUP";
    case SIGINT: return "SIGINT";
    case SIGQUIT: return "SIGQUIT";
    case SIGILL: return "SIGILL";
    case SIGABRT: return "SIGABRT";
    case SIGBUS: return "SIGBUS";
    case SIGFPE: return "SIGFPE";
    case SIGKILL: return "SIGKILL";
    case SIGSEGV: return "SIGSEGV";
    case SIGPIPE: return "SIGPIPE";
    case SIGALRM: return "SIGALRM";
    case SIGTERM: return "SIGTERM";
    case SIGUSR1: return "SIGUSR1";
    case SIGUSR2: return "SIGUSR2";
    default: return "signal " + std::to_string(signal);
  }
}

std::string describe(const ExitStatus& status) {
  if (status.signaled) return "was killed by signal " + std::to_string(status.signal) + " (" + signal_name(status.signal) + ")";
  return "exited with code " + std::to_string(status.code);
}

ExitAction on_exit(const ProcessSpec& spec, const ExitStatus& status, int restarts_done) {
  if (spec.role == Role::kPrimary && status.success()) return ExitAction::kEndRun;
  if (spec.restart == RestartPolicy::kOnFailure && restarts_done < spec.max_restarts) return ExitAction::kRestart;
  return ExitAction::kFail;
}

}  // namespace edgefly::launch
