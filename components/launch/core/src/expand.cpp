// ${VAR} expansion for launch files (see expand.hpp for the precedence rules).
#include "edgefly/launch/expand.hpp"

#include <cctype>

extern char** environ;  // POSIX; the launcher hands this snapshot to every child as the base env

namespace edgefly::launch {

Variables::Variables(std::map<std::string, std::string> environment) : environment_(std::move(environment)) {}

std::map<std::string, std::string> Variables::from_environ() {
  std::map<std::string, std::string> env;
  for (char** entry = environ; entry != nullptr && *entry != nullptr; ++entry) {
    const std::string kv(*entry);
    const auto eq = kv.find('=');
    if (eq != std::string::npos && eq > 0) env.emplace(kv.substr(0, eq), kv.substr(eq + 1));
  }
  return env;
}

void Variables::set(const std::string& key, const std::string& value) { overrides_[key] = value; }
void Variables::set_default(const std::string& key, const std::string& value) { defaults_[key] = value; }

std::optional<std::string> Variables::get(const std::string& key) const {
  for (const auto* source : {&overrides_, &environment_, &defaults_}) {
    const auto it = source->find(key);
    if (it != source->end()) return it->second;
  }
  return std::nullopt;
}

bool is_identifier(const std::string& name) {
  if (name.empty() || std::isdigit(static_cast<unsigned char>(name[0]))) return false;
  for (const char c : name) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_')) return false;
  }
  return true;
}

namespace {

// Finds the '}' closing the "${" whose body starts at `from`, skipping nested "${...}" in fallbacks.
std::size_t find_closing_brace(const std::string& text, std::size_t from) {
  int depth = 1;
  for (std::size_t i = from; i < text.size(); ++i) {
    if (text[i] == '$' && i + 1 < text.size() && text[i + 1] == '{') {
      ++depth;
      ++i;
    } else if (text[i] == '}' && --depth == 0) {
      return i;
    }
  }
  return std::string::npos;
}

std::string expand_depth(const std::string& text, const Variables& vars, int depth) {
  constexpr int kMaxDepth = 8;  // fallbacks nest; this bounds a pathological "${a:-${b:-${...}}}"
  if (depth > kMaxDepth) throw ExpandError("variables nested more than 8 levels deep in '" + text + "'");
  std::string out;
  out.reserve(text.size());
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] != '$') {
      out += text[i];
      continue;
    }
    if (text.compare(i, 3, "$${") == 0) {  // escape: literal "${"
      out += "${";
      i += 2;
      continue;
    }
    if (i + 1 >= text.size() || text[i + 1] != '{') {  // "$$", "$1", "$HOME": shell text, left alone
      out += '$';
      continue;
    }
    const std::size_t body = i + 2;
    const std::size_t close = find_closing_brace(text, body);
    if (close == std::string::npos) {
      throw ExpandError("'${' without a closing '}' in '" + text + "' (write $${ for a literal ${)");
    }
    const std::string inner = text.substr(body, close - body);
    const auto sep = inner.find(":-");
    const std::string name = inner.substr(0, sep);
    if (!is_identifier(name)) {
      throw ExpandError("'${" + inner + "}': '" + name + "' is not a variable name ([A-Za-z_][A-Za-z0-9_]*)");
    }
    const auto value = vars.get(name);
    if (value) {
      out += *value;
    } else if (sep != std::string::npos) {
      out += expand_depth(inner.substr(sep + 2), vars, depth + 1);
    } else {
      throw ExpandError("undefined variable ${" + name + "} (set it in the environment, with --var " + name +
                        "=VALUE, in the file's vars: section, or write ${" + name + ":-default})");
    }
    i = close;
  }
  return out;
}

}  // namespace

std::string expand(const std::string& text, const Variables& vars) { return expand_depth(text, vars, 0); }

std::pair<std::string, std::string> parse_assignment(const std::string& key_equals_value) {
  const auto eq = key_equals_value.find('=');
  if (eq == std::string::npos) {
    throw std::invalid_argument("'" + key_equals_value + "' is not KEY=VALUE");
  }
  std::string key = key_equals_value.substr(0, eq);
  if (!is_identifier(key)) {
    throw std::invalid_argument("'" + key_equals_value + "': '" + key + "' is not a name ([A-Za-z_][A-Za-z0-9_]*)");
  }
  return {std::move(key), key_equals_value.substr(eq + 1)};
}

}  // namespace edgefly::launch
