// libFuzzer target: the YAML config loader (params::Table) with real component schemas, the MPC's
// (mpc::bind) and the relay's (relay::bind). Property: any text yields an error list or a valid
// table, never a crash, hang or sanitizer report; a table that validates prints and reloads its
// own YAML to the same values. The first byte picks the schema, the rest is the YAML document (and
// its first line is also tried as a --set override).
#include "edgefly/command_relay/relay_params.hpp"
#include "edgefly/common/params.hpp"
#include "edgefly/mpc/params.hpp"

#include <cstdint>
#include <cstdlib>
#include <string>

namespace {

template <class P, class Bind>
void exercise(const std::string& text, Bind bind) {
  P p;
  edgefly::params::Table t;
  bind(t, p);
  (void)t.load_yaml_string(text);
  (void)t.set(text.substr(0, text.find('\n')));
  if (!t.validate().empty()) return;
  // Round trip: what a valid table prints must load back into a fresh table without complaint.
  const std::string dumped = t.yaml();
  P q;
  edgefly::params::Table u;
  bind(u, q);
  if (!u.load_yaml_string(dumped).empty() || !u.validate().empty() || u.yaml() != dumped) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const std::string text(reinterpret_cast<const char*>(data + 1), size - 1);
  try {
    if (data[0] % 2 == 0)
      exercise<edgefly::mpc::Params>(text, [](edgefly::params::Table& t, edgefly::mpc::Params& p) { edgefly::mpc::bind(t, p); });
    else
      exercise<edgefly::relay::Params>(text, [](edgefly::params::Table& t, edgefly::relay::Params& p) { edgefly::relay::bind(t, p); });
  } catch (const edgefly::params::ConfigError&) {
    // The documented way to refuse a config.
  }
  return 0;
}
