#pragma once
// Replaces the global operator new/delete of the ONE translation unit (test
// binary) that includes it, so that tests can count heap allocations.
// operator new is malloc here, so free() is the matching release; GCC cannot
// see that through the replacement.
#include <atomic>
#include <cstdlib>
#include <new>

namespace hmpc::testing {
inline std::atomic<long> g_allocations{0};
inline std::atomic<bool> g_counting{false};

/// Heap allocations made by f().
template <class F>
long count_allocations(F&& f) {
  g_allocations = 0;
  g_counting = true;
  f();
  g_counting = false;
  return g_allocations.load();
}
}  // namespace hmpc::testing

#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

void* operator new(std::size_t n) {
  if (hmpc::testing::g_counting.load(std::memory_order_relaxed))
    hmpc::testing::g_allocations.fetch_add(1);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void* operator new(std::size_t n, std::align_val_t a) {
  if (hmpc::testing::g_counting.load(std::memory_order_relaxed))
    hmpc::testing::g_allocations.fetch_add(1);
  const auto al = static_cast<std::size_t>(a);
  if (void* p = std::aligned_alloc(al, (n + al - 1) & ~(al - 1))) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n, std::align_val_t a) { return operator new(n, a); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
