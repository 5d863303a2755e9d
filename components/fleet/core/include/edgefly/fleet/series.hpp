// A statistics series of the fleet executables, bounded at construction: samples beyond the
// capacity are counted, not stored, so adding one never allocates on the control path.
#pragma once

#include <cstdint>
#include <vector>

namespace edgefly::fleet {

struct Series {
  std::vector<double> v;
  std::uint64_t dropped = 0;  // samples that did not fit
  explicit Series(std::size_t capacity) { v.reserve(capacity); }
  void add(double x) {
    if (v.size() < v.capacity()) v.push_back(x);
    else ++dropped;
  }
};

}  // namespace edgefly::fleet
