// Host identity for the timing chain: a command whose edge_host_id equals the relay's own id was
// stamped on the same machine, hence the same clock, so the T_ttre / T_tter split is exact.
#pragma once

#include <cstdint>
#include <string_view>

namespace edgefly {

/// FNV-1a, 64 bit.
std::uint64_t fnv1a64(std::string_view bytes);

/// FNV-1a 64 of /proc/sys/kernel/random/boot_id (trailing whitespace stripped): equal for every
/// process, network namespace and container on one booted kernel. 0 if unreadable; 0 never matches.
std::uint64_t host_id();
/// The host id of a boot id's text as read from that file (trailing whitespace stripped); 0 if empty.
std::uint64_t host_id_from_boot_id(std::string_view boot_id);

}  // namespace edgefly
