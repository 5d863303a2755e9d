// Reading the MPC core keys out of a node config and writing the identified model into it
// (see mpc_config.hpp).
#include <edgefly/identify/identify.hpp>
#include <edgefly/identify/mpc_config.hpp>
#include <edgefly/identify/recording.hpp>

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

namespace edgefly::identify {
namespace {

/// The node at a dotted key, nested ("model: {roll_gain: 1}") or flat at the top ("model.roll_gain: 1").
YAML::Node find_key(const YAML::Node& doc, const std::string& key) {
  if (!doc.IsMap()) return YAML::Node(YAML::NodeType::Undefined);
  if (const YAML::Node flat = doc[key]) return flat;
  const auto dot = key.find('.');
  if (dot == std::string::npos) return YAML::Node(YAML::NodeType::Undefined);
  const YAML::Node child = doc[key.substr(0, dot)];
  if (!child) return YAML::Node(YAML::NodeType::Undefined);
  return find_key(child, key.substr(dot + 1));
}

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

std::string model_block(const mpc::Params& p) {
  std::ostringstream s;
  s << "model:\n"
    << "  drag_coefficients_1ps: [" << number(p.drag_coefficients_1ps[0]) << ", " << number(p.drag_coefficients_1ps[1])
    << ", " << number(p.drag_coefficients_1ps[2]) << "]\n"
    << "  roll_gain: " << number(p.roll_gain) << "\n"
    << "  pitch_gain: " << number(p.pitch_gain) << "\n"
    << "  roll_time_constant_s: " << number(p.roll_time_constant_s) << "\n"
    << "  pitch_time_constant_s: " << number(p.pitch_time_constant_s) << "\n"
    << "  thrust_scale: " << number(p.thrust_scale) << "\n";
  return s.str();
}

YAML::Node parse(const std::string& text, const std::string& name) {
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(name + ": line " + std::to_string(e.mark.line + 1) + ": " + e.msg + " (not valid YAML)");
  }
}

}  // namespace

mpc::Params mpc_params_from_yaml(const std::string& text, const std::string& name) {
  const YAML::Node doc = parse(text, name);
  mpc::Params p;
  if (doc.IsNull()) return p;
  if (!doc.IsMap()) throw InputError(name + ": expected a map of keys at the top (an MPC config)");
  params::Table table;
  mpc::bind(table, p);
  std::vector<std::string> errors;
  for (const auto& key : table.keys()) {
    const YAML::Node value = find_key(doc, key);
    if (!value) continue;
    YAML::Emitter e;
    e << YAML::Flow << value;
    for (auto& err : table.set(key + "=" + e.c_str())) errors.push_back(std::move(err));
  }
  // The MPC would not start on an invalid config: do not identify from (or write into) one.
  if (errors.empty()) errors = table.validate();
  if (!errors.empty()) throw InputError(name + ": " + params::join(errors));
  return p;
}

std::string render_mpc_config(const std::string& base_text, const mpc::Params& identified, const std::string& header) {
  std::ostringstream out;
  {
    std::istringstream h(header);
    for (std::string line; std::getline(h, line);) out << "# " << line << "\n";
  }
  const YAML::Node doc = parse(base_text, "base config");
  if (!doc.IsNull() && !doc.IsMap()) throw InputError("base config: expected a map of keys at the top (an MPC config)");
  bool has_model = doc.IsMap() && doc["model"];
  if (doc.IsMap())
    for (const auto& kv : doc) has_model = has_model || kv.first.as<std::string>().rfind("model.", 0) == 0;

  if (!has_model) {
    // Keep the base verbatim (its comments document the deployment) and append the model.
    out << base_text;
    if (!base_text.empty() && base_text.back() != '\n') out << "\n";
    if (!base_text.empty()) out << "\n# Identified model (edgefly-identify), paper Eq. 1.\n";
    out << model_block(identified);
  } else {
    YAML::Node d = YAML::Clone(doc);
    std::vector<std::string> flat;
    for (const auto& kv : d)
      if (kv.first.as<std::string>().rfind("model.", 0) == 0) flat.push_back(kv.first.as<std::string>());
    for (const auto& k : flat) d.remove(k);
    const YAML::Node m = YAML::Load(model_block(identified));
    if (!d["model"].IsMap()) d["model"] = YAML::Node(YAML::NodeType::Map);
    for (const auto& kv : m["model"]) d["model"][kv.first.as<std::string>()] = kv.second;
    d["model"]["drag_coefficients_1ps"].SetStyle(YAML::EmitterStyle::Flow);
    YAML::Emitter e;
    e << d;
    out << "# (re-emitted from the base config, whose comments are not kept)\n" << e.c_str() << "\n";
  }
  // Self-check: the file must give back exactly the identified model when the MPC reads it.
  const std::string text = out.str();
  const mpc::Params back = mpc_params_from_yaml(text, "identified config");
  const ParamVec want = to_vector(identified), got = to_vector(back);
  for (int i = 0; i < kNp; ++i) {
    const auto u = static_cast<std::size_t>(i);
    if (std::abs(want[u] - got[u]) > 1e-5 * (1.0 + std::abs(want[u])))
      throw std::logic_error(std::string("identified config: ") + kParamKeys[u] + " reads back as " + number(got[u]) +
                             ", wrote " + number(want[u]));
  }
  return text;
}

std::string read_text_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot read (missing file or no permission)");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void write_text_file(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw InputError(path + ": cannot write (missing folder or no permission)");
  out << text;
  if (!out.flush()) throw InputError(path + ": write failed");
}

}  // namespace edgefly::identify
