// One schema per component: every configuration key is declared once, with its default (the value
// the bound field holds), its allowed range or choices and a one-line help. The same table loads YAML,
// applies command-line overrides, validates (every error at once), and prints the documentation and
// a JSON schema, so docs, the Helm values schema and the code cannot drift apart.
//
// No YAML or JSON types appear in this header, so core libraries can declare their parameters
// without pulling in a parser.
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace edgefly::params {

/// Raised by load/override/validate helpers that give up (the message lists every problem, one a line).
class ConfigError : public std::runtime_error {
 public:
  explicit ConfigError(const std::string& what) : std::runtime_error(what) {}
};

class Table {
 public:
  static constexpr double kInf = std::numeric_limits<double>::infinity();

  Table();
  ~Table();
  Table(Table&&) noexcept;
  Table& operator=(Table&&) noexcept;

  // ---- declarations: key is a dotted path ("mpc.weights.position"); the field's current value is the default
  void add(const std::string& key, double* field, const std::string& help, double min = -kInf, double max = kInf);
  void add(const std::string& key, int* field, const std::string& help, int min = std::numeric_limits<int>::min(),
           int max = std::numeric_limits<int>::max());
  void add(const std::string& key, bool* field, const std::string& help);
  /// A string; with choices, the value must be one of them.
  void add(const std::string& key, std::string* field, const std::string& help,
           const std::vector<std::string>& choices = {});
  /// A list of numbers; size 0 means any length; every element within [min, max].
  void add(const std::string& key, std::vector<double>* field, const std::string& help, std::size_t size = 0,
           double min = -kInf, double max = kInf);
  /// A cross-field rule: returns an error message ("key: why (fix)") or nothing.
  void rule(std::function<std::optional<std::string>()> check);

  // ---- sources, applied in order: YAML file(s), then overrides. Unknown keys and type errors are errors.
  /// Loads a YAML document. `root` selects a sub-map (e.g. "mpc") or "" for the whole file.
  std::vector<std::string> load_yaml_file(const std::string& path, const std::string& root = "");
  std::vector<std::string> load_yaml_string(const std::string& text, const std::string& root = "");
  /// One override "key=value" (value parsed as YAML, so "[1, 2]" and "true" work).
  std::vector<std::string> set(const std::string& key_equals_value);

  /// Range and choice checks of every field, then every rule. Empty means valid.
  std::vector<std::string> validate() const;

  /// Loads the file (if not empty), applies overrides and validates; throws ConfigError listing
  /// every problem at once.
  void load_or_throw(const std::string& yaml_path, const std::vector<std::string>& overrides,
                     const std::string& root = "");
  /// The same with several files, loaded in order: a later file overrides the keys it sets (a
  /// profile on top of a base config), the overrides come last.
  void load_or_throw(const std::vector<std::string>& yaml_paths, const std::vector<std::string>& overrides,
                     const std::string& root = "");

  // ---- documentation
  std::string markdown() const;     // a table: key, type, default, range, help
  std::string json_schema() const;  // JSON Schema (draft-07) of the keys, nested by the dotted path
  std::string yaml() const;         // the current values as YAML (what a run actually used)
  std::vector<std::string> keys() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Joins errors into one message, one per line.
std::string join(const std::vector<std::string>& errors);

}  // namespace edgefly::params
