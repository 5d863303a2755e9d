// Start order of a launch: every process after the processes named in its `after` list, otherwise
// in file order, so a reader of the file can predict the order.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "edgefly/launch/launch_spec.hpp"

namespace edgefly::launch {

/// Indices into `processes` in start order. Throws std::invalid_argument naming the cycle
/// ("cycle in after: a -> b -> a") or an unknown name.
std::vector<std::size_t> start_order(const std::vector<ProcessSpec>& processes);

/// One cycle as names ("a -> b -> a"), or nothing when the `after` graph is acyclic. Unknown names
/// are ignored here (validate() reports them).
std::optional<std::string> find_cycle(const std::vector<ProcessSpec>& processes);

}  // namespace edgefly::launch
