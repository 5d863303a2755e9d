// params::Table: declarations, YAML loading, overrides, validation and documentation output.
#include "edgefly/common/params.hpp"

#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <variant>

namespace edgefly::params {
namespace {

enum class Kind { kDouble, kInt, kBool, kString, kDoubleList };

struct Field {
  std::string key;
  Kind kind;
  void* ptr;
  std::string help;
  double min = -Table::kInf;
  double max = Table::kInf;
  std::vector<std::string> choices;
  std::size_t size = 0;
  std::string default_text;
};

std::string fmt_double(double v) {
  std::ostringstream s;
  s.precision(12);
  s << v;
  return s.str();
}

std::string value_text(const Field& f) {
  switch (f.kind) {
    case Kind::kDouble: return fmt_double(*static_cast<double*>(f.ptr));
    case Kind::kInt: return std::to_string(*static_cast<int*>(f.ptr));
    case Kind::kBool: return *static_cast<bool*>(f.ptr) ? "true" : "false";
    case Kind::kString: return "\"" + *static_cast<std::string*>(f.ptr) + "\"";
    case Kind::kDoubleList: {
      std::string out = "[";
      const auto& v = *static_cast<std::vector<double>*>(f.ptr);
      for (std::size_t i = 0; i < v.size(); ++i) out += (i ? ", " : "") + fmt_double(v[i]);
      return out + "]";
    }
  }
  return "?";
}

std::string kind_name(Kind k) {
  switch (k) {
    case Kind::kDouble: return "number";
    case Kind::kInt: return "integer";
    case Kind::kBool: return "boolean";
    case Kind::kString: return "string";
    case Kind::kDoubleList: return "list of numbers";
  }
  return "?";
}

std::string range_text(const Field& f) {
  if (f.kind == Kind::kString) {
    if (f.choices.empty()) return "";
    std::string out = "one of ";
    for (std::size_t i = 0; i < f.choices.size(); ++i) out += (i ? ", " : "") + f.choices[i];
    return out;
  }
  if (f.kind == Kind::kBool) return "";
  std::string out;
  if (f.kind == Kind::kDoubleList && f.size) out = std::to_string(f.size) + " values";
  const bool lo = std::isfinite(f.min) && f.min > -2147483648.0;
  const bool hi = std::isfinite(f.max) && f.max < 2147483647.0;
  if (lo || hi) {
    if (!out.empty()) out += ", each ";
    out += "[" + (lo ? fmt_double(f.min) : std::string("-inf")) + ", " + (hi ? fmt_double(f.max) : std::string("inf")) + "]";
  }
  return out;
}

// Assigns one YAML scalar/sequence to a field; returns an error message or "".
std::string assign(const Field& f, const YAML::Node& node) {
  const auto expected = [&](const std::string& got) {
    return f.key + ": expected " + kind_name(f.kind) + ", got " + got;
  };
  try {
    switch (f.kind) {
      case Kind::kDouble: {
        if (!node.IsScalar()) return expected("a " + std::string(node.IsSequence() ? "list" : "map"));
        const std::string s = node.Scalar();
        if (s == ".nan" || s == "nan" || s == "NaN") {
          *static_cast<double*>(f.ptr) = std::nan("");
        } else {
          *static_cast<double*>(f.ptr) = node.as<double>();
        }
        return "";
      }
      case Kind::kInt: {
        if (!node.IsScalar()) return expected("a " + std::string(node.IsSequence() ? "list" : "map"));
        const double d = node.as<double>();
        if (!std::isfinite(d) || std::floor(d) != d || std::fabs(d) > 2e9) return expected("'" + node.Scalar() + "'");
        *static_cast<int*>(f.ptr) = static_cast<int>(d);
        return "";
      }
      case Kind::kBool:
        if (!node.IsScalar()) return expected("a non-scalar");
        *static_cast<bool*>(f.ptr) = node.as<bool>();
        return "";
      case Kind::kString:
        if (!node.IsScalar()) return expected("a non-scalar");
        *static_cast<std::string*>(f.ptr) = node.Scalar();
        return "";
      case Kind::kDoubleList: {
        if (!node.IsSequence()) return expected("'" + (node.IsScalar() ? node.Scalar() : std::string("a map")) + "'");
        std::vector<double> v;
        for (const auto& e : node) v.push_back(e.as<double>());
        *static_cast<std::vector<double>*>(f.ptr) = v;
        return "";
      }
    }
  } catch (const YAML::Exception&) {
    return expected("'" + (node.IsScalar() ? node.Scalar() : std::string("?")) + "'");
  }
  return "";
}

}  // namespace

struct Table::Impl {
  std::vector<Field> fields;
  std::map<std::string, std::size_t> index;
  std::vector<std::function<std::optional<std::string>()>> rules;

  void add(Field f) {
    f.default_text = value_text(f);
    if (index.count(f.key)) throw std::logic_error("params: key declared twice: " + f.key);
    index[f.key] = fields.size();
    fields.push_back(std::move(f));
  }

  bool is_prefix(const std::string& path) const {
    const std::string p = path + ".";
    for (const auto& f : fields)
      if (f.key.compare(0, p.size(), p) == 0) return true;
    return false;
  }

  void walk(const YAML::Node& node, const std::string& path, std::vector<std::string>& errors) {
    if (auto it = index.find(path); it != index.end()) {
      if (auto e = assign(fields[it->second], node); !e.empty()) errors.push_back(e);
      return;
    }
    if (!path.empty() && !is_prefix(path)) {
      errors.push_back(path + ": unknown key (valid keys: see --print-config or the docs)");
      return;
    }
    if (!node.IsMap()) {
      if (node.IsNull() && !path.empty()) return;  // an empty section
      errors.push_back((path.empty() ? std::string("<document>") : path) + ": expected a map of keys");
      return;
    }
    for (const auto& kv : node) {
      if (!kv.first.IsScalar()) {
        errors.push_back((path.empty() ? std::string("<document>") : path) + ": a key must be a plain name");
        continue;
      }
      const std::string k = kv.first.as<std::string>();
      walk(kv.second, path.empty() ? k : path + "." + k, errors);
    }
  }
};

Table::Table() : impl_(std::make_unique<Impl>()) {}
Table::~Table() = default;
Table::Table(Table&&) noexcept = default;
Table& Table::operator=(Table&&) noexcept = default;

void Table::add(const std::string& key, double* field, const std::string& help, double min, double max) {
  impl_->add({key, Kind::kDouble, field, help, min, max, {}, 0, {}});
}
void Table::add(const std::string& key, int* field, const std::string& help, int min, int max) {
  impl_->add({key, Kind::kInt, field, help, static_cast<double>(min), static_cast<double>(max), {}, 0, {}});
}
void Table::add(const std::string& key, bool* field, const std::string& help) {
  impl_->add({key, Kind::kBool, field, help, -kInf, kInf, {}, 0, {}});
}
void Table::add(const std::string& key, std::string* field, const std::string& help,
                const std::vector<std::string>& choices) {
  impl_->add({key, Kind::kString, field, help, -kInf, kInf, choices, 0, {}});
}
void Table::add(const std::string& key, std::vector<double>* field, const std::string& help, std::size_t size,
                double min, double max) {
  impl_->add({key, Kind::kDoubleList, field, help, min, max, {}, size, {}});
}
void Table::rule(std::function<std::optional<std::string>()> check) { impl_->rules.push_back(std::move(check)); }

std::vector<std::string> Table::load_yaml_string(const std::string& text, const std::string& root) {
  std::vector<std::string> errors;
  YAML::Node doc;
  try {
    doc = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    return {"YAML syntax error at line " + std::to_string(e.mark.line + 1) + ": " + e.msg};
  }
  if (!root.empty()) {
    if (!doc.IsMap() || !doc[root]) return {};
    doc = doc[root];
  }
  if (doc.IsNull()) return {};
  impl_->walk(doc, "", errors);
  return errors;
}

std::vector<std::string> Table::load_yaml_file(const std::string& path, const std::string& root) {
  std::ifstream in(path);
  if (!in) return {path + ": cannot open config file (check the path given to --config)"};
  std::stringstream ss;
  ss << in.rdbuf();
  auto errors = load_yaml_string(ss.str(), root);
  for (auto& e : errors) e = path + ": " + e;
  return errors;
}

std::vector<std::string> Table::set(const std::string& key_equals_value) {
  const auto eq = key_equals_value.find('=');
  if (eq == std::string::npos || eq == 0)
    return {"--set " + key_equals_value + ": expected KEY=VALUE (e.g. --set mpc.horizon_steps=50)"};
  const std::string key = key_equals_value.substr(0, eq);
  const auto it = impl_->index.find(key);
  if (it == impl_->index.end()) return {"--set " + key + ": unknown key"};
  YAML::Node node;
  try {
    node = YAML::Load(key_equals_value.substr(eq + 1));
  } catch (const YAML::Exception& e) {
    return {"--set " + key + ": cannot parse value '" + key_equals_value.substr(eq + 1) + "'"};
  }
  if (auto e = assign(impl_->fields[it->second], node); !e.empty()) return {"--set " + e};
  return {};
}

std::vector<std::string> Table::validate() const {
  std::vector<std::string> errors;
  for (const auto& f : impl_->fields) {
    const auto range = [&](double v, const std::string& what) {
      if (!std::isfinite(v) || v < f.min || v > f.max)
        errors.push_back(f.key + what + ": " + fmt_double(v) + " is outside the allowed range " + range_text(f));
    };
    switch (f.kind) {
      case Kind::kDouble: range(*static_cast<double*>(f.ptr), ""); break;
      case Kind::kInt: range(*static_cast<int*>(f.ptr), ""); break;
      case Kind::kBool: break;
      case Kind::kString:
        if (!f.choices.empty()) {
          const auto& v = *static_cast<std::string*>(f.ptr);
          bool ok = false;
          for (const auto& c : f.choices) ok = ok || c == v;
          if (!ok) errors.push_back(f.key + ": '" + v + "' is not " + range_text(f));
        }
        break;
      case Kind::kDoubleList: {
        const auto& v = *static_cast<std::vector<double>*>(f.ptr);
        if (f.size && v.size() != f.size)
          errors.push_back(f.key + ": has " + std::to_string(v.size()) + " values, needs " + std::to_string(f.size));
        for (std::size_t i = 0; i < v.size(); ++i) range(v[i], "[" + std::to_string(i) + "]");
        break;
      }
    }
  }
  if (errors.empty()) {  // cross-field rules assume each field is in range
    for (const auto& r : impl_->rules)
      if (auto e = r()) errors.push_back(*e);
  }
  return errors;
}

void Table::load_or_throw(const std::string& yaml_path, const std::vector<std::string>& overrides,
                          const std::string& root) {
  load_or_throw(yaml_path.empty() ? std::vector<std::string>{} : std::vector<std::string>{yaml_path}, overrides, root);
}

void Table::load_or_throw(const std::vector<std::string>& yaml_paths, const std::vector<std::string>& overrides,
                          const std::string& root) {
  std::vector<std::string> errors;
  for (const auto& path : yaml_paths) {
    auto e = load_yaml_file(path, root);
    errors.insert(errors.end(), e.begin(), e.end());
  }
  for (const auto& o : overrides) {
    auto e = set(o);
    errors.insert(errors.end(), e.begin(), e.end());
  }
  if (errors.empty()) errors = validate();
  if (!errors.empty()) throw ConfigError(join(errors));
}

std::string Table::markdown() const {
  std::ostringstream out;
  out << "| key | type | default | allowed | meaning |\n|---|---|---|---|---|\n";
  for (const auto& f : impl_->fields)
    out << "| `" << f.key << "` | " << kind_name(f.kind) << " | `" << f.default_text << "` | " << range_text(f)
        << " | " << f.help << " |\n";
  return out.str();
}

namespace {

// The declared keys as a tree by their dotted path, children in declaration order (YAML output) and
// looked up by name (the JSON schema sorts them, as nlohmann's object does).
struct KeyTree {
  std::vector<std::pair<std::string, KeyTree>> children;
  const Field* field = nullptr;
  KeyTree& child(const std::string& k) {
    for (auto& [name, n] : children)
      if (name == k) return n;
    children.emplace_back(k, KeyTree{});
    return children.back().second;
  }
};

KeyTree key_tree(const std::vector<Field>& fields) {
  KeyTree root;
  for (const auto& f : fields) {
    KeyTree* n = &root;
    std::stringstream ss(f.key);
    for (std::string p; std::getline(ss, p, '.');) n = &n->child(p);
    n->field = &f;
  }
  return root;
}

// A field's current value through yaml-cpp's emitter: strings double-quoted and escaped (a value
// with a newline, a quote or a backslash loads back unchanged), lists in flow style.
void emit_value(YAML::Emitter& e, const Field& f) {
  switch (f.kind) {
    case Kind::kDouble: e << *static_cast<double*>(f.ptr); break;
    case Kind::kInt: e << *static_cast<int*>(f.ptr); break;
    case Kind::kBool: e << *static_cast<bool*>(f.ptr); break;
    case Kind::kString: e << YAML::DoubleQuoted << *static_cast<std::string*>(f.ptr); break;
    case Kind::kDoubleList:
      e << YAML::Flow << YAML::BeginSeq;
      for (double v : *static_cast<std::vector<double>*>(f.ptr)) e << v;
      e << YAML::EndSeq;
      break;
  }
}

void emit_yaml(YAML::Emitter& e, const KeyTree& n) {
  e << YAML::BeginMap;
  for (const auto& [k, child] : n.children) {
    e << YAML::Key << k << YAML::Value;
    if (child.field)
      emit_value(e, *child.field);
    else
      emit_yaml(e, child);
  }
  e << YAML::EndMap;
}

// Bounds beyond int's range are the "no bound" defaults of add(); they are left out of the schema.
bool has_bound(double v) { return std::isfinite(v) && v > -2147483648.0 && v < 2147483647.0; }

nlohmann::json bound(const Field& f, double v) {
  if (f.kind == Kind::kInt) return static_cast<long long>(v);
  return v;
}

nlohmann::json field_schema(const Field& f) {
  nlohmann::json o = {{"description", f.help}};
  const auto bounds = [&](nlohmann::json& into) {
    if (has_bound(f.min)) into["minimum"] = bound(f, f.min);
    if (has_bound(f.max)) into["maximum"] = bound(f, f.max);
  };
  switch (f.kind) {
    case Kind::kDouble: o["type"] = "number"; bounds(o); break;
    case Kind::kInt: o["type"] = "integer"; bounds(o); break;
    case Kind::kBool: o["type"] = "boolean"; break;
    case Kind::kString:
      o["type"] = "string";
      if (!f.choices.empty()) o["enum"] = f.choices;
      break;
    case Kind::kDoubleList: {
      nlohmann::json items = {{"type", "number"}};
      bounds(items);
      o["type"] = "array";
      o["items"] = items;
      if (f.size) o["minItems"] = o["maxItems"] = f.size;
      break;
    }
  }
  return o;
}

nlohmann::json object_schema(const KeyTree& n) {
  if (n.field) return field_schema(*n.field);
  nlohmann::json props = nlohmann::json::object();
  for (const auto& [k, child] : n.children) props[k] = object_schema(child);
  return {{"type", "object"}, {"additionalProperties", false}, {"properties", props}};
}

}  // namespace

std::string Table::yaml() const {
  if (impl_->fields.empty()) return "";
  YAML::Emitter e;
  e.SetDoublePrecision(12);  // what a run used, readable (0.1, not 0.10000000000000001)
  emit_yaml(e, key_tree(impl_->fields));
  if (!e.good()) throw std::logic_error("params: YAML emitter: " + e.GetLastError());
  return std::string(e.c_str()) + "\n";
}

std::string Table::json_schema() const {
  nlohmann::json schema = object_schema(key_tree(impl_->fields));
  schema["$schema"] = "http://json-schema.org/draft-07/schema#";
  return schema.dump(2) + "\n";
}

std::vector<std::string> Table::keys() const {
  std::vector<std::string> k;
  for (const auto& f : impl_->fields) k.push_back(f.key);
  return k;
}

std::string join(const std::vector<std::string>& errors) {
  std::string out;
  for (std::size_t i = 0; i < errors.size(); ++i) out += (i ? "\n" : "") + errors[i];
  return out;
}

}  // namespace edgefly::params
