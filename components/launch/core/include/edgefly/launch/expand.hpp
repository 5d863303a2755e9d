// ${VAR} expansion for launch files. Values come from --var (highest priority), then the
// environment, then defaults (the file's `vars:` section and built-ins such as RUN_NAME).
// Only "${" is special, so shell text such as `sh -c 'echo $$ $1'` passes through untouched.
#pragma once

#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>

namespace edgefly::launch {

class ExpandError : public std::runtime_error {
 public:
  explicit ExpandError(const std::string& what) : std::runtime_error(what) {}
};

class Variables {
 public:
  /// `environment` is a snapshot (tests pass their own; main passes from_environ()).
  explicit Variables(std::map<std::string, std::string> environment = {});
  static std::map<std::string, std::string> from_environ();

  void set(const std::string& key, const std::string& value);          // --var: beats everything
  void set_default(const std::string& key, const std::string& value);  // loses to env and --var
  std::optional<std::string> get(const std::string& key) const;
  const std::map<std::string, std::string>& environment() const { return environment_; }

 private:
  std::map<std::string, std::string> overrides_;
  std::map<std::string, std::string> environment_;
  std::map<std::string, std::string> defaults_;
};

/// Expands ${NAME} and ${NAME:-fallback} (the fallback is itself expanded); "$${" gives a
/// literal "${". Throws ExpandError naming the variable on an undefined name or a missing "}".
std::string expand(const std::string& text, const Variables& vars);

/// Splits "KEY=VALUE" (VALUE may be empty or contain '='). Throws std::invalid_argument when KEY
/// is empty or not [A-Za-z_][A-Za-z0-9_]*.
std::pair<std::string, std::string> parse_assignment(const std::string& key_equals_value);

/// True for [A-Za-z_][A-Za-z0-9_]*, the names ${...} and env keys accept.
bool is_identifier(const std::string& name);

}  // namespace edgefly::launch
