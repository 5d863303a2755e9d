// Dependency order of a launch (see start_order.hpp).
#include "edgefly/launch/start_order.hpp"

#include <functional>
#include <map>
#include <stdexcept>

namespace edgefly::launch {

namespace {

std::map<std::string, std::size_t> index_by_name(const std::vector<ProcessSpec>& processes) {
  std::map<std::string, std::size_t> index;
  for (std::size_t i = 0; i < processes.size(); ++i) index.emplace(processes[i].name, i);
  return index;
}

}  // namespace

std::optional<std::string> find_cycle(const std::vector<ProcessSpec>& processes) {
  const auto index = index_by_name(processes);
  enum class Mark { kNew, kOnPath, kDone };
  std::vector<Mark> mark(processes.size(), Mark::kNew);
  std::vector<std::size_t> path;
  std::optional<std::string> cycle;

  std::function<bool(std::size_t)> visit = [&](std::size_t i) {
    mark[i] = Mark::kOnPath;
    path.push_back(i);
    for (const auto& dep : processes[i].after) {
      const auto it = index.find(dep);
      if (it == index.end()) continue;
      const std::size_t j = it->second;
      if (mark[j] == Mark::kOnPath) {
        // The path from j back to i plus the edge i -> j closes the cycle; print it in `after` order.
        std::string text;
        bool on = false;
        for (const auto k : path) {
          on = on || k == j;
          if (on) text += processes[k].name + " -> ";
        }
        cycle = text + processes[j].name;
        return true;
      }
      if (mark[j] == Mark::kNew && visit(j)) return true;
    }
    path.pop_back();
    mark[i] = Mark::kDone;
    return false;
  };
  for (std::size_t i = 0; i < processes.size(); ++i) {
    if (mark[i] == Mark::kNew && visit(i)) return cycle;
  }
  return std::nullopt;
}

std::vector<std::size_t> start_order(const std::vector<ProcessSpec>& processes) {
  const auto index = index_by_name(processes);
  for (const auto& p : processes) {
    for (const auto& dep : p.after) {
      if (index.count(dep) == 0) throw std::invalid_argument(p.name + ".after: unknown process '" + dep + "'");
    }
  }
  if (const auto cycle = find_cycle(processes)) throw std::invalid_argument("cycle in after: " + *cycle);

  // Repeatedly take the first process (in file order) whose dependencies are all placed: n is a
  // handful of processes, so O(n^2) keeps the rule obvious.
  std::vector<bool> placed(processes.size(), false);
  std::vector<std::size_t> order;
  while (order.size() < processes.size()) {
    for (std::size_t i = 0; i < processes.size(); ++i) {
      if (placed[i]) continue;
      bool deps_placed = true;
      for (const auto& dep : processes[i].after) deps_placed = deps_placed && placed[index.at(dep)];
      if (deps_placed) {
        placed[i] = true;
        order.push_back(i);
        break;
      }
    }
  }
  return order;
}

}  // namespace edgefly::launch
