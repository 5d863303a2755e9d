// `--vehicles N` of the fleet executables: sugar for `--set fleet.vehicles=N`, rewritten before the
// common command line is parsed so that validation and --print-config see it like any other key.
#pragma once

#include <string>
#include <vector>

namespace edgefly::fleet {

/// Returns argv with every "--vehicles N" / "--vehicles=N" replaced by "--set fleet.vehicles=N".
inline std::vector<std::string> rewrite_vehicles_flag(int argc, char** argv) {
  std::vector<std::string> out;
  for (int i = 0; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--vehicles" && i + 1 < argc) {
      out.push_back("--set");
      out.push_back(std::string("fleet.vehicles=") + argv[++i]);
    } else if (a.rfind("--vehicles=", 0) == 0) {
      out.push_back("--set");
      out.push_back("fleet.vehicles=" + a.substr(11));
    } else {
      out.push_back(a);
    }
  }
  return out;
}

/// argv-style pointers into `args` (valid while args lives).
inline std::vector<char*> as_argv(std::vector<std::string>& args) {
  std::vector<char*> out;
  for (auto& a : args) out.push_back(a.data());
  out.push_back(nullptr);
  return out;
}

}  // namespace edgefly::fleet
