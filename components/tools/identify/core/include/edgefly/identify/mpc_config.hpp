// The MPC configuration edgefly-identify reads (initial guess) and writes (identified model): a
// complete edgefly-mpc --config file = the base config with only the model.* keys replaced, so it
// can be passed to the MPC as is. YAML stays inside the .cpp (yaml-cpp is private).
#pragma once

#include <edgefly/mpc/params.hpp>

#include <string>

namespace edgefly::identify {

/// The MPC core parameters a node config sets (other keys, e.g. namespace or metrics.port, are
/// ignored; the defaults of mpc::Params fill the rest), validated by the MPC schema. Throws InputError
/// naming file and key (and the range or rule) on a type error or an invalid value.
mpc::Params mpc_params_from_yaml(const std::string& yaml_text, const std::string& name);

/// The base config text with model.* replaced by the values of `identified`. When the base has no
/// model section, its text (and comments) is kept verbatim and the section is appended; otherwise
/// the document is re-emitted. `header` (lines without '#') is prepended as a comment. An empty base
/// gives a file with only the model section (a valid MPC config on its own: the rest defaults).
std::string render_mpc_config(const std::string& base_text, const mpc::Params& identified,
                              const std::string& header);

std::string read_text_file(const std::string& path);  // throws InputError naming the file
void write_text_file(const std::string& path, const std::string& text);

}  // namespace edgefly::identify
