// Launch YAML -> LaunchSpec, collecting every problem with its key and line (see launch_file.hpp).
#include "edgefly/launch/launch_file.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <set>
#include <sstream>

#include "edgefly/launch/start_order.hpp"

namespace edgefly::launch {

namespace {

std::string join_problems(const std::string& source, const std::vector<std::string>& problems) {
  std::string text = source + ": invalid launch file (" + std::to_string(problems.size()) +
                     (problems.size() == 1 ? " problem)" : " problems)");
  for (const auto& p : problems) text += "\n  - " + p;
  return text;
}

bool is_name(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.';
  });
}

std::string join(const std::vector<std::string>& items, const std::string& sep) {
  std::string out;
  for (const auto& item : items) out += (out.empty() ? "" : sep) + item;
  return out;
}

// Walks the YAML tree; every accessor records a problem (and returns nothing) instead of throwing,
// so one pass reports everything.
class Reader {
 public:
  explicit Reader(Variables& vars) : vars_(vars) {}

  void problem(const YAML::Node& node, const std::string& where, const std::string& what) {
    std::string line;
    if (node.IsDefined() && node.Mark().line >= 0) line = "line " + std::to_string(node.Mark().line + 1) + ": ";
    problems_.push_back(line + where + ": " + what);
  }
  void problem(const std::string& where, const std::string& what) { problems_.push_back(where + ": " + what); }
  std::vector<std::string>& problems() { return problems_; }

  void check_keys(const YAML::Node& map, const std::string& where, const std::vector<std::string>& allowed) {
    for (const auto& kv : map) {
      const auto key = kv.first.Scalar();
      if (std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
        problem(kv.first, where.empty() ? key : where + "." + key, "unknown key (allowed: " + join(allowed, ", ") + ")");
      }
    }
  }

  /// A scalar, ${VAR}-expanded.
  std::optional<std::string> text(const YAML::Node& node, const std::string& where) {
    if (!node.IsScalar()) {
      problem(node, where, "must be a single value (a string or number), got a " + kind(node));
      return std::nullopt;
    }
    try {
      return expand(node.Scalar(), vars_);
    } catch (const ExpandError& e) {
      problem(node, where, e.what());
      return std::nullopt;
    }
  }

  /// A number in [min, max] (min exclusive when `min_exclusive`); strings like "${DUR}" are expanded first.
  std::optional<double> number(const YAML::Node& node, const std::string& where, double min, bool min_exclusive,
                               double max = 1e9) {
    const auto s = text(node, where);
    if (!s) return std::nullopt;
    char* end = nullptr;
    errno = 0;
    const double value = std::strtod(s->c_str(), &end);
    if (s->empty() || end != s->c_str() + s->size() || errno != 0 || !std::isfinite(value)) {
      problem(node, where, "must be a number, got '" + *s + "'");
      return std::nullopt;
    }
    const bool below = min_exclusive ? value <= min : value < min;
    if (below || value > max) {
      std::ostringstream range;
      range << (min_exclusive ? "> " : ">= ") << min << (max < 1e9 ? " and <= " + std::to_string(max) : "");
      problem(node, where, "must be " + range.str() + ", got " + *s);
      return std::nullopt;
    }
    return value;
  }

  std::optional<int> integer(const YAML::Node& node, const std::string& where, int min, int max) {
    const auto v = number(node, where, min, false, max);
    if (!v) return std::nullopt;
    if (*v != static_cast<double>(static_cast<long long>(*v))) {
      problem(node, where, "must be a whole number, got " + std::to_string(*v));
      return std::nullopt;
    }
    return static_cast<int>(*v);
  }

  /// A list of scalars (a single scalar is accepted as a one-element list when `allow_scalar`).
  std::optional<std::vector<std::string>> list(const YAML::Node& node, const std::string& where, bool allow_scalar) {
    if (allow_scalar && node.IsScalar()) {
      auto one = text(node, where);
      if (!one) return std::nullopt;
      return std::vector<std::string>{*one};
    }
    if (!node.IsSequence()) {
      problem(node, where, "must be a list, got a " + kind(node));
      return std::nullopt;
    }
    std::vector<std::string> items;
    bool ok = true;
    for (std::size_t i = 0; i < node.size(); ++i) {
      auto item = text(node[i], where + "[" + std::to_string(i) + "]");
      ok = ok && item.has_value();
      if (item) items.push_back(*item);
    }
    if (!ok) return std::nullopt;
    return items;
  }

  /// A map of environment variables: NAME: value.
  std::map<std::string, std::string> env(const YAML::Node& node, const std::string& where) {
    std::map<std::string, std::string> out;
    if (!node.IsMap()) {
      problem(node, where, "must be a map of NAME: value, got a " + kind(node));
      return out;
    }
    for (const auto& kv : node) {
      const auto key = kv.first.Scalar();
      if (!is_identifier(key)) {
        problem(kv.first, where + "." + key, "is not a variable name ([A-Za-z_][A-Za-z0-9_]*)");
        continue;
      }
      if (const auto value = text(kv.second, where + "." + key)) out[key] = *value;
    }
    return out;
  }

  static std::string kind(const YAML::Node& node) {
    switch (node.Type()) {
      case YAML::NodeType::Map: return "map";
      case YAML::NodeType::Sequence: return "list";
      case YAML::NodeType::Scalar: return "single value";
      case YAML::NodeType::Null: return "empty value";
      default: return "missing value";
    }
  }

 private:
  Variables& vars_;
  std::vector<std::string> problems_;
};

const std::vector<std::string> kTopKeys = {"vars", "run_dir", "env", "duration_s", "stop_timeout_s",
                                           "ready_timeout_s", "processes"};
const std::vector<std::string> kProcessKeys = {"name",   "command", "after",           "env",
                                               "netns",  "cwd",     "role",            "ready",
                                               "ready_timeout_s", "stop_timeout_s", "stop_signal",
                                               "restart", "max_restarts", "restart_delay_s"};

ReadyCheck read_ready(Reader& r, const YAML::Node& node, const std::string& where) {
  ReadyCheck check;
  if (!node.IsMap() || node.size() != 1) {
    r.problem(node, where,
              "must be a map with exactly one of log_contains: TEXT, http: URL, delay_s: SECONDS (e.g. "
              "{log_contains: \"Server is running\"})");
    return check;
  }
  r.check_keys(node, where, {"log_contains", "http", "delay_s"});
  if (node["log_contains"]) {
    if (const auto s = r.text(node["log_contains"], where + ".log_contains")) {
      if (s->empty()) r.problem(node["log_contains"], where + ".log_contains", "must not be empty");
      check = {ReadyCheck::Kind::kLogContains, *s, 0.0};
    }
  } else if (node["http"]) {
    if (const auto s = r.text(node["http"], where + ".http")) {
      if (!parse_http_url(*s)) {
        r.problem(node["http"], where + ".http", "'" + *s + "' is not an http://host:port/path URL (https is not supported)");
      }
      check = {ReadyCheck::Kind::kHttp, *s, 0.0};
    }
  } else if (node["delay_s"]) {
    if (const auto d = r.number(node["delay_s"], where + ".delay_s", 0.0, false)) check = {ReadyCheck::Kind::kDelay, "", *d};
  }
  return check;
}

ProcessSpec read_process(Reader& r, const YAML::Node& node, const std::string& index_where, double ready_timeout_s,
                         double stop_timeout_s) {
  ProcessSpec p;
  p.ready_timeout_s = ready_timeout_s;
  p.stop_timeout_s = stop_timeout_s;
  p.stop_signal = SIGINT;
  if (!node.IsMap()) {
    r.problem(node, index_where, "must be a map with at least name: and command:");
    return p;
  }
  std::string where = index_where;
  if (!node["name"]) {
    r.problem(node, where + ".name", "is required (a unique name, used for the log file logs/<name>.log)");
  } else if (const auto name = r.text(node["name"], where + ".name")) {
    p.name = *name;
    if (!is_name(p.name)) {
      r.problem(node["name"], where + ".name", "'" + p.name + "' may only use letters, digits, '_', '-' and '.'");
    } else if (p.name == "launch") {
      r.problem(node["name"], where + ".name", "'launch' is reserved for the launcher's own messages; pick another");
    }
    where += " (" + p.name + ")";
  }
  r.check_keys(node, where, kProcessKeys);

  if (!node["command"]) {
    r.problem(node, where + ".command", "is required: the argv as a list, e.g. [edgefly-mpc, --config, mpc.yaml]");
  } else if (node["command"].IsScalar()) {
    r.problem(node["command"], where + ".command",
              "must be a list of arguments, e.g. [edgefly-mpc, --config, mpc.yaml]; for a shell line use [sh, -c, '...']");
  } else if (auto cmd = r.list(node["command"], where + ".command", false)) {
    if (cmd->empty() || (*cmd)[0].empty()) {
      r.problem(node["command"], where + ".command", "must name a program as its first element");
    }
    p.command = std::move(*cmd);
  }
  if (node["after"]) {
    if (auto after = r.list(node["after"], where + ".after", true)) p.after = std::move(*after);
  }
  if (node["env"]) p.env = r.env(node["env"], where + ".env");
  if (node["netns"]) {
    if (const auto ns = r.text(node["netns"], where + ".netns")) {
      p.netns = *ns;
      if (!is_name(p.netns)) r.problem(node["netns"], where + ".netns", "'" + p.netns + "' is not a namespace name");
    }
  }
  if (node["cwd"]) {
    if (const auto cwd = r.text(node["cwd"], where + ".cwd")) p.cwd = *cwd;
  }
  if (node["role"]) {
    if (const auto role = r.text(node["role"], where + ".role")) {
      if (*role == "service") {
        p.role = Role::kService;
      } else if (*role == "primary") {
        p.role = Role::kPrimary;
      } else {
        r.problem(node["role"], where + ".role", "must be service or primary, got '" + *role + "'");
      }
    }
  }
  if (node["ready"]) p.ready = read_ready(r, node["ready"], where + ".ready");
  if (node["ready_timeout_s"]) {
    if (const auto v = r.number(node["ready_timeout_s"], where + ".ready_timeout_s", 0.0, true)) p.ready_timeout_s = *v;
  }
  if (node["stop_timeout_s"]) {
    if (const auto v = r.number(node["stop_timeout_s"], where + ".stop_timeout_s", 0.0, true)) p.stop_timeout_s = *v;
  }
  if (node["stop_signal"]) {
    if (const auto s = r.text(node["stop_signal"], where + ".stop_signal")) {
      if (const auto sig = parse_stop_signal(*s)) {
        p.stop_signal = *sig;
      } else {
        r.problem(node["stop_signal"], where + ".stop_signal", "must be INT or TERM, got '" + *s + "'");
      }
    }
  }
  if (node["restart"]) {
    if (const auto s = r.text(node["restart"], where + ".restart")) {
      if (*s == "on-failure") {
        p.restart = RestartPolicy::kOnFailure;
      } else if (*s == "never" || *s == "no") {
        p.restart = RestartPolicy::kNever;
      } else {
        r.problem(node["restart"], where + ".restart", "must be never or on-failure, got '" + *s + "'");
      }
    }
  }
  if (node["max_restarts"]) {
    if (const auto v = r.integer(node["max_restarts"], where + ".max_restarts", 0, 1000)) p.max_restarts = *v;
    if (p.restart == RestartPolicy::kNever) {
      r.problem(node["max_restarts"], where + ".max_restarts", "has no effect without restart: on-failure");
    }
  }
  if (node["restart_delay_s"]) {
    if (const auto v = r.number(node["restart_delay_s"], where + ".restart_delay_s", 0.0, false)) p.restart_delay_s = *v;
  }
  return p;
}

}  // namespace

LaunchFileError::LaunchFileError(const std::string& source, std::vector<std::string> problems)
    : std::runtime_error(join_problems(source, problems)), problems_(std::move(problems)) {}

std::optional<HttpUrl> parse_http_url(const std::string& url) {
  const std::string scheme = "http://";
  if (url.compare(0, scheme.size(), scheme) != 0) return std::nullopt;
  const std::string rest = url.substr(scheme.size());
  const auto slash = rest.find('/');
  const std::string authority = rest.substr(0, slash);
  HttpUrl out;
  out.path = slash == std::string::npos ? "/" : rest.substr(slash);
  const auto colon = authority.rfind(':');
  out.host = authority.substr(0, colon);
  if (out.host.empty()) return std::nullopt;
  if (colon != std::string::npos) {
    const std::string port = authority.substr(colon + 1);
    if (port.empty() || port.size() > 5 || !std::all_of(port.begin(), port.end(), ::isdigit)) return std::nullopt;
    out.port = std::stoi(port);
    if (out.port < 1 || out.port > 65535) return std::nullopt;
  }
  return out;
}

std::optional<int> parse_stop_signal(const std::string& text) {
  if (text == "INT" || text == "SIGINT") return SIGINT;
  if (text == "TERM" || text == "SIGTERM") return SIGTERM;
  return std::nullopt;
}

std::vector<std::string> validate(const LaunchSpec& spec) {
  std::vector<std::string> problems;
  std::set<std::string> names;
  for (const auto& p : spec.processes) {
    if (!p.name.empty() && !names.insert(p.name).second) {
      problems.push_back("processes: name '" + p.name + "' is used twice (names must be unique)");
    }
  }
  for (const auto& p : spec.processes) {
    for (const auto& dep : p.after) {
      if (dep == p.name) {
        problems.push_back(p.name + ".after: names itself");
      } else if (names.count(dep) == 0) {
        problems.push_back(p.name + ".after: unknown process '" + dep + "' (known: " +
                           join(std::vector<std::string>(names.begin(), names.end()), ", ") + ")");
      }
    }
  }
  if (const auto cycle = find_cycle(spec.processes)) {
    problems.push_back("processes: cycle in after: " + *cycle + " (no process of the cycle could ever start)");
  }
  return problems;
}

LaunchSpec parse_launch_yaml(const std::string& yaml_text, const std::string& source, Variables vars) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw LaunchFileError(source, {"line " + std::to_string(e.mark.line + 1) + ": YAML syntax: " + e.msg});
  }
  if (!root.IsMap()) throw LaunchFileError(source, {"the top level must be a map with a processes: list"});

  Reader r(vars);
  LaunchSpec spec;
  spec.source = source;
  r.check_keys(root, "", kTopKeys);

  // vars first: they are defaults for everything below, and may use the environment themselves.
  if (root["vars"]) {
    if (!root["vars"].IsMap()) {
      r.problem(root["vars"], "vars", "must be a map of NAME: default value");
    } else {
      for (const auto& kv : root["vars"]) {
        const auto key = kv.first.Scalar();
        if (!is_identifier(key)) {
          r.problem(kv.first, "vars." + key, "is not a variable name ([A-Za-z_][A-Za-z0-9_]*)");
        } else if (const auto value = r.text(kv.second, "vars." + key)) {
          vars.set_default(key, *value);
        }
      }
    }
  }
  const YAML::Node run_dir = root["run_dir"] ? root["run_dir"] : YAML::Node(std::string("runs/${RUN_NAME}"));
  if (const auto dir = r.text(run_dir, "run_dir")) {
    spec.run_dir = *dir;
    if (spec.run_dir.empty()) r.problem(run_dir, "run_dir", "must not be empty");
  }
  vars.set("RUN_DIR", spec.run_dir);

  if (root["env"]) spec.env = r.env(root["env"], "env");
  if (root["duration_s"]) spec.duration_s = r.number(root["duration_s"], "duration_s", 0.0, true);
  double stop_timeout_s = 5.0;   // long enough for a node to flush a recorder file on SIGINT
  double ready_timeout_s = 10.0;  // a DDS participant discovers and is healthy well within this
  if (root["stop_timeout_s"]) stop_timeout_s = r.number(root["stop_timeout_s"], "stop_timeout_s", 0.0, true).value_or(5.0);
  if (root["ready_timeout_s"]) {
    ready_timeout_s = r.number(root["ready_timeout_s"], "ready_timeout_s", 0.0, true).value_or(10.0);
  }

  const YAML::Node processes = root["processes"];
  if (!processes) {
    r.problem("processes", "is required: a list of {name, command, ...}");
  } else if (!processes.IsSequence() || processes.size() == 0) {
    r.problem(processes, "processes", "must be a non-empty list of {name, command, ...}");
  } else {
    for (std::size_t i = 0; i < processes.size(); ++i) {
      spec.processes.push_back(
          read_process(r, processes[i], "processes[" + std::to_string(i) + "]", ready_timeout_s, stop_timeout_s));
    }
  }
  auto& problems = r.problems();
  const auto cross = validate(spec);  // also after field errors: the user gets the whole list in one pass
  problems.insert(problems.end(), cross.begin(), cross.end());
  if (!problems.empty()) throw LaunchFileError(source, problems);
  return spec;
}

LaunchSpec load_launch_file(const std::string& path, Variables vars) {
  std::ifstream in(path);
  if (!in) throw LaunchFileError(path, {"cannot read the file (check the path given with --file)"});
  std::stringstream text;
  text << in.rdbuf();
  std::error_code ec;
  const auto dir = std::filesystem::absolute(std::filesystem::path(path), ec).parent_path();
  vars.set_default("LAUNCH_DIR", dir.string());
  return parse_launch_yaml(text.str(), path, std::move(vars));
}

}  // namespace edgefly::launch
