// Reads and validates a launch YAML file into a LaunchSpec. Every problem is reported at once, each
// naming the key ("processes[2] (mpc).ready_timeout_s: ..."), the value and the fix, so a user
// fixes a file in one pass. yaml-cpp stays inside the .cpp.
#pragma once

#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "edgefly/launch/expand.hpp"
#include "edgefly/launch/launch_spec.hpp"

namespace edgefly::launch {

/// The message lists every problem, one a line, each prefixed with the source file.
class LaunchFileError : public std::runtime_error {
 public:
  LaunchFileError(const std::string& source, std::vector<std::string> problems);
  const std::vector<std::string>& problems() const { return problems_; }

 private:
  std::vector<std::string> problems_;
};

/// Parses and validates YAML text; `source` names it in messages. Variables: the file's `vars:`
/// become defaults, then run_dir is expanded and exported as ${RUN_DIR} to the rest of the file.
/// Throws LaunchFileError.
LaunchSpec parse_launch_yaml(const std::string& yaml_text, const std::string& source, Variables vars);

/// Reads `path` and parses it; also defines ${LAUNCH_DIR} (the file's absolute directory) as a
/// default, so a file can name configs next to it. Throws LaunchFileError (also when unreadable).
LaunchSpec load_launch_file(const std::string& path, Variables vars);

/// Cross-process rules on an already parsed spec: unique names, known `after` names, no cycles.
/// Empty means valid. parse_launch_yaml already applies it; exposed for specs built in code.
std::vector<std::string> validate(const LaunchSpec& spec);

}  // namespace edgefly::launch

namespace edgefly::launch {

/// The parts of a readiness URL; only plain http:// is supported (health endpoints on loopback).
struct HttpUrl {
  std::string host;
  int port = 80;
  std::string path = "/";
};
/// Parses "http://host[:port][/path]"; nothing when the scheme is not http or the port is bad.
std::optional<HttpUrl> parse_http_url(const std::string& url);

/// "INT"/"SIGINT" -> SIGINT, "TERM"/"SIGTERM" -> SIGTERM; nothing otherwise.
std::optional<int> parse_stop_signal(const std::string& text);

}  // namespace edgefly::launch
