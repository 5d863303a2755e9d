// The relay's names for the host identity (implemented once, in edgefly/common/host_id.hpp).
#pragma once

#include "edgefly/common/host_id.hpp"

namespace edgefly::relay {
using edgefly::fnv1a64;
inline std::uint64_t local_host_id() { return edgefly::host_id(); }
}  // namespace edgefly::relay
