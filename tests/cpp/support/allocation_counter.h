#pragma once
// Counts the heap allocations of a test executable: replaces the global operator new/delete.
// Include it in exactly one source file of a test (each tests/cpp/<folder>/<name>_test.cc is
// its own executable). Read ttbot::test_support::Allocations() before and after the code under test.

#include <atomic>
#include <cstdlib>
#include <new>

namespace ttbot::test_support {
inline std::atomic<long> g_allocations{0};
inline long Allocations() { return g_allocations.load(std::memory_order_relaxed); }
}  // namespace ttbot::test_support

void* operator new(std::size_t n) {
  ttbot::test_support::g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
