// Allocation checks for the per-cycle paths (test only). Two counters, because Eigen allocates
// through malloc and everything else through operator new: a replaced global operator new counts
// the latter, Eigen's EIGEN_RUNTIME_NO_MALLOC check (see eigen_no_malloc.hpp) the former. The code
// under test must be compiled with eigen_no_malloc.hpp force-included, so edgefly_add_alloc_test()
// (CMakeLists.txt here) compiles the libraries under test again into the test binary.
#pragma once

namespace edgefly::test {

struct Allocations {
  long operator_new = 0;  // operator new / new[] calls (std::string, std::vector, ...)
  long eigen = 0;         // Eigen heap allocations (aligned_malloc & co.)
  long total() const { return operator_new + eigen; }
};

/// Counts the allocations of the calling thread while alive; Eigen's heap is forbidden meanwhile
/// (each attempt counted, and the allocation still made: the test reports, it does not crash).
class AllocationScope {
 public:
  AllocationScope();
  ~AllocationScope();
  AllocationScope(const AllocationScope&) = delete;
  AllocationScope& operator=(const AllocationScope&) = delete;
  /// What was counted so far in this scope.
  Allocations counted() const;
};

}  // namespace edgefly::test
