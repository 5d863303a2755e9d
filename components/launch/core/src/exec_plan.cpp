// LaunchSpec -> ExecPlan (see exec_plan.hpp).
#include "edgefly/launch/exec_plan.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <sstream>

#include "edgefly/launch/exit_policy.hpp"

namespace edgefly::launch {

namespace {

bool is_executable_file(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode) && ::access(path.c_str(), X_OK) == 0;
}

std::string join_words(const std::vector<std::string>& words) {
  std::string out;
  for (const auto& w : words) out += (out.empty() ? "" : " ") + shell_quote(w);
  return out;
}

std::string seconds(double s) {
  std::ostringstream os;
  os << s << " s";
  return os.str();
}

std::string describe_ready(const ProcessSpec& p) {
  switch (p.ready.kind) {
    case ReadyCheck::Kind::kStarted: return "as soon as it is started";
    case ReadyCheck::Kind::kLogContains:
      return "when a log line contains \"" + p.ready.text + "\" (timeout " + seconds(p.ready_timeout_s) + ")";
    case ReadyCheck::Kind::kHttp: return "when GET " + p.ready.text + " answers 2xx (timeout " + seconds(p.ready_timeout_s) + ")";
    case ReadyCheck::Kind::kDelay: return seconds(p.ready.delay_s) + " after start";
  }
  return "";
}

}  // namespace

std::optional<std::string> find_executable(const std::string& program, const std::string& path_env,
                                           const std::string& cwd) {
  if (program.empty()) return std::nullopt;
  if (program.find('/') != std::string::npos) {
    const std::string path = (program[0] != '/' && !cwd.empty()) ? cwd + "/" + program : program;
    if (is_executable_file(path)) return program;  // exec'd as written, after the child's chdir
    return std::nullopt;
  }
  std::size_t start = 0;
  while (start <= path_env.size()) {
    const auto colon = path_env.find(':', start);
    std::string dir = path_env.substr(start, colon == std::string::npos ? std::string::npos : colon - start);
    if (dir.empty()) dir = ".";  // POSIX: an empty PATH entry means the current directory
    const std::string candidate = dir + "/" + program;
    if (is_executable_file(candidate)) return candidate;
    if (colon == std::string::npos) break;
    start = colon + 1;
  }
  return std::nullopt;
}

std::string shell_quote(const std::string& word) {
  if (!word.empty() && word.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789"
                                              "_-+./:=,@%") == std::string::npos) {
    return word;
  }
  std::string out = "'";
  for (const char c : word) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

Plans make_plans(const LaunchSpec& spec, const PlanOptions& options) {
  Plans result;
  std::string bin_path;
  for (const auto& dir : options.bin_dirs) {
    std::error_code ec;
    bin_path += std::filesystem::absolute(dir, ec).string() + ":";
  }
  for (const auto& p : spec.processes) {
    ExecPlan plan;
    plan.name = p.name;
    plan.cwd = p.cwd;
    plan.log_path = spec.run_dir + "/logs/" + p.name + ".log";

    std::map<std::string, std::string> env = options.base_env;
    const auto base_path = env.count("PATH") != 0 ? env["PATH"] : std::string("/usr/local/bin:/usr/bin:/bin");
    if (!bin_path.empty()) {
      env["PATH"] = bin_path + base_path;
      plan.added_env["PATH"] = env["PATH"];
    }
    for (const auto* source : {&spec.env, &p.env}) {
      for (const auto& [k, v] : *source) {
        env[k] = v;
        plan.added_env[k] = v;
      }
    }
    for (const auto& [k, v] : std::map<std::string, std::string>{{"EDGEFLY_RUN_DIR", spec.run_dir},
                                                                   {"EDGEFLY_PROCESS_NAME", p.name}}) {
      env[k] = v;
      plan.added_env[k] = v;
    }
    for (const auto& [k, v] : env) plan.envp.push_back(k + "=" + v);

    // The process's own PATH (which the launch file may have changed) decides the lookup, as it
    // would for a shell started with that environment.
    const std::string path_env = env.count("PATH") != 0 ? env["PATH"] : base_path;
    plan.argv = p.command;
    if (!p.command.empty()) {
      if (const auto exe = find_executable(p.command[0], path_env, p.cwd)) {
        plan.argv[0] = *exe;
      } else {
        result.problems.push_back(p.name + ".command: program '" + p.command[0] + "' not found" +
                                  (p.command[0].find('/') != std::string::npos ? "" : " on PATH (" + path_env + ")") +
                                  "; build it, pass --bin-dir DIR, or fix the name");
      }
    }
    if (!p.netns.empty()) {
      const auto ip = find_executable("ip", path_env + ":/usr/sbin:/sbin");
      if (!ip) result.problems.push_back(p.name + ".netns: 'ip' (iproute2) not found, needed for netns: " + p.netns);
      std::vector<std::string> wrapped = {ip.value_or("ip"), "netns", "exec", p.netns};
      wrapped.insert(wrapped.end(), plan.argv.begin(), plan.argv.end());
      plan.argv = std::move(wrapped);
    }
    result.plans.push_back(std::move(plan));
  }
  return result;
}

std::string describe_plans(const LaunchSpec& spec, const Plans& plans, const std::vector<std::size_t>& order) {
  std::ostringstream os;
  os << "launch file: " << spec.source << "\n";
  os << "run dir:     " << spec.run_dir << "\n";
  os << "duration:    " << (spec.duration_s ? seconds(*spec.duration_s) + " after every process is ready" : "until stopped")
     << "\n";
  os << "start order:";
  for (const auto i : order) os << " " << spec.processes[i].name;
  os << "\n";
  int n = 0;
  for (const auto i : order) {
    const auto& p = spec.processes[i];
    const auto& plan = plans.plans[i];
    os << "\n[" << ++n << "] " << p.name << "\n";
    os << "    command: " << join_words(plan.argv) << "\n";
    if (!plan.cwd.empty()) os << "    cwd:     " << plan.cwd << "\n";
    os << "    env:    ";
    for (const auto& [k, v] : plan.added_env) os << " " << k << "=" << shell_quote(v);
    os << "\n";
    os << "    after:   ";
    for (const auto& dep : p.after) os << dep << (&dep == &p.after.back() ? "" : ", ");
    os << (p.after.empty() ? "-" : "") << "\n";
    os << "    ready:   " << describe_ready(p) << "\n";
    os << "    role:    " << (p.role == Role::kPrimary ? "primary (exit 0 ends the run)" : "service (must run until stopped)")
       << "; restart "
       << (p.restart == RestartPolicy::kOnFailure ? "on-failure, at most " + std::to_string(p.max_restarts) + "x after " +
                                                        seconds(p.restart_delay_s)
                                                  : std::string("never"))
       << "\n";
    os << "    stop:    " << signal_name(p.stop_signal) << ", SIGKILL after " << seconds(p.stop_timeout_s) << "\n";
    os << "    log:     " << plan.log_path << "\n";
  }
  for (const auto& problem : plans.problems) os << "\nproblem: " << problem;
  if (!plans.problems.empty()) os << "\n";
  return os.str();
}

}  // namespace edgefly::launch
