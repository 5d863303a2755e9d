// What a process exit means for the run, as a pure function of the spec and the exit status, so
// the supervisor's loop only acts on the decision and the rules are unit-tested.
#pragma once

#include <string>

#include "edgefly/launch/launch_spec.hpp"

namespace edgefly::launch {

struct ExitStatus {
  bool signaled = false;  // true: killed by `signal`; false: exited with `code`
  int code = 0;
  int signal = 0;
  bool success() const { return !signaled && code == 0; }
};

/// From a waitpid() status word.
ExitStatus exit_status_from_wait(int wait_status);

/// "exited with code 1" / "was killed by signal 9 (SIGKILL)".
std::string describe(const ExitStatus& status);

/// "SIGKILL" for 9, "signal 42" for one without a common name.
std::string signal_name(int signal);

enum class ExitAction {
  kEndRun,   // a primary exited 0: the run is over, stop the rest, exit 0
  kRestart,  // restart: on-failure and restarts left
  kFail,     // an unexpected exit: stop the rest, exit non-zero
};

/// Decision for a process that exited while the run was not stopping. `restarts_done` counts the
/// restarts already made. A service exiting is always a failure (even with code 0): it was meant to
/// run until stopped.
ExitAction on_exit(const ProcessSpec& spec, const ExitStatus& status, int restarts_done);

}  // namespace edgefly::launch
