// Force-included (-include) into every translation unit of an allocation test, before anything
// else: makes Eigen report its own heap use. Eigen allocates through malloc, which an operator new
// counter never sees; with EIGEN_RUNTIME_NO_MALLOC every Eigen heap allocation asks
// is_malloc_allowed(), and it does so through eigen_assert, which NDEBUG (the release builds the
// tests run in) would compile out. This eigen_assert stays on and hands a failure to
// edgefly_test_eigen_assert_failed (alloc_check.cpp): a forbidden allocation is counted, any other
// failed Eigen assertion aborts with its text.
#pragma once

#define EIGEN_RUNTIME_NO_MALLOC 1

void edgefly_test_eigen_assert_failed(const char* condition, const char* file, int line);

#define eigen_assert(x) ((x) ? static_cast<void>(0) : edgefly_test_eigen_assert_failed(#x, __FILE__, __LINE__))
