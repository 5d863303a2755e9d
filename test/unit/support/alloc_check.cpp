// Replaced global allocation functions that count per thread, and the Eigen assertion hook (see
// alloc_check.hpp, eigen_no_malloc.hpp).
#include "alloc_check.hpp"

#include <Eigen/Core>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <new>

namespace {
thread_local bool t_counting = false;
thread_local long t_operator_new = 0;
thread_local long t_eigen = 0;

void* counted_malloc(std::size_t size) {
  if (t_counting) ++t_operator_new;
  if (void* p = std::malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}

void* counted_aligned(std::size_t size, std::align_val_t al) {
  if (t_counting) ++t_operator_new;
  const auto a = static_cast<std::size_t>(al);
  if (void* p = std::aligned_alloc(a, (size + a - 1) / a * a)) return p;
  throw std::bad_alloc();
}
}  // namespace

void edgefly_test_eigen_assert_failed(const char* condition, const char* file, int line) {
  if (std::strstr(condition, "heap allocation is forbidden") != nullptr) {
    ++t_eigen;  // EIGEN_RUNTIME_NO_MALLOC: Eigen asked for heap memory while it was forbidden
    return;
  }
  std::fprintf(stderr, "%s:%d: Eigen assertion failed: %s\n", file, line, condition);
  std::abort();
}

void* operator new(std::size_t size) { return counted_malloc(size); }
void* operator new[](std::size_t size) { return counted_malloc(size); }
void* operator new(std::size_t size, std::align_val_t al) { return counted_aligned(size, al); }
void* operator new[](std::size_t size, std::align_val_t al) { return counted_aligned(size, al); }
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  if (t_counting) ++t_operator_new;
  return std::malloc(size ? size : 1);
}
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept {
  if (t_counting) ++t_operator_new;
  return std::malloc(size ? size : 1);
}
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"  // GCC cannot see that new uses malloc here
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
#pragma GCC diagnostic pop

namespace edgefly::test {

AllocationScope::AllocationScope() {
  t_operator_new = 0;
  t_eigen = 0;
  Eigen::internal::set_is_malloc_allowed(false);
  t_counting = true;
}

AllocationScope::~AllocationScope() {
  t_counting = false;
  Eigen::internal::set_is_malloc_allowed(true);
}

Allocations AllocationScope::counted() const { return {t_operator_new, t_eigen}; }

}  // namespace edgefly::test
