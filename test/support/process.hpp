// Test support: run a child process with captured output, wait with timeouts, never leave it behind.
#pragma once

#include <chrono>
#include <functional>
#include <map>
#include <string>
#include <vector>

namespace edgefly::test {

class Process {
 public:
  /// Starts argv[0] (looked up on PATH) with extra environment variables; output goes to a temp file.
  Process(const std::vector<std::string>& argv, const std::map<std::string, std::string>& env = {});
  ~Process();  // SIGTERM, then SIGKILL after 3 s
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;

  int pid() const { return pid_; }
  bool running();
  /// Waits for exit; returns the exit code, 128+signal if killed, or -1 on timeout.
  int wait(std::chrono::milliseconds timeout);
  void signal(int sig);
  /// Everything the process wrote to stdout and stderr so far.
  std::string output() const;
  /// Polls output() until it contains `text`; false on timeout or exit.
  bool wait_for_output(const std::string& text, std::chrono::milliseconds timeout);

 private:
  int pid_ = -1;
  int status_ = 0;
  bool exited_ = false;
  std::string log_path_;
};

/// Polls pred every 10 ms until true or timeout.
bool wait_until(const std::function<bool()>& pred, std::chrono::milliseconds timeout);

/// A free TCP/UDP port on 127.0.0.1 (bind to 0 and read back).
int free_port();

}  // namespace edgefly::test
