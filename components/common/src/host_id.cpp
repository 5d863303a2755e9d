// Host id from the kernel's boot id (shared by containers on one host, unlike the hostname).
#include "edgefly/common/host_id.hpp"

#include <fstream>
#include <string>

namespace edgefly {

std::uint64_t fnv1a64(std::string_view bytes) {
  std::uint64_t h = 0xcbf29ce484222325ULL;  // FNV-1a 64 offset basis
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 0x100000001b3ULL;  // FNV-1a 64 prime
  }
  return h;
}

std::uint64_t host_id_from_boot_id(std::string_view id) {
  while (!id.empty() && (id.back() == '\n' || id.back() == '\r' || id.back() == ' ' || id.back() == '\t'))
    id.remove_suffix(1);
  return id.empty() ? 0 : fnv1a64(id);
}

std::uint64_t host_id() {
  std::ifstream f("/proc/sys/kernel/random/boot_id");
  std::string id;
  if (!f || !std::getline(f, id)) return 0;
  return host_id_from_boot_id(id);
}

}  // namespace edgefly
