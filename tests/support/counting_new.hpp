#pragma once
// Replaces the global operator new/delete of the ONE translation unit (test
// binary) that includes it, so that tests can count heap allocations.
// operator new is malloc here, so free() is the matching release; GCC cannot
// see that through the replacement.
//
// malloc, calloc, realloc and the aligned forms are replaced too (defined in
// the executable, they interpose for every library of the process): Eigen's
// heap matrices come from malloc, not operator new (EIGEN_MALLOC_ALREADY_ALIGNED),
// and would otherwise go uncounted. They forward to glibc's __libc_*
// entry points. Not under AddressSanitizer, whose runtime owns malloc: there
// only operator new is counted.
#include <atomic>
#include <cstdlib>
#include <new>

namespace hmpc::testing {
inline std::atomic<long> g_allocations{0};
inline std::atomic<bool> g_counting{false};
/// When set, a malloc-family call counts only if this returns true for its
/// caller's address (a process that hosts an interpreter counts the C++
/// side alone); operator new always counts.
inline bool (*g_malloc_filter)(const void* caller) = nullptr;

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

#if defined(__SANITIZE_ADDRESS__)
#define HMPC_COUNT_MALLOC 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define HMPC_COUNT_MALLOC 0
#endif
#endif
#ifndef HMPC_COUNT_MALLOC
#define HMPC_COUNT_MALLOC 1
#endif

#if HMPC_COUNT_MALLOC
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void __libc_free(void*);

inline void hmpc_count_malloc(const void* caller) {
  if (hmpc::testing::g_counting.load(std::memory_order_relaxed) &&
      (!hmpc::testing::g_malloc_filter || hmpc::testing::g_malloc_filter(caller)))
    hmpc::testing::g_allocations.fetch_add(1);
}
void* malloc(std::size_t n) {
  hmpc_count_malloc(__builtin_return_address(0));
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t size) {
  hmpc_count_malloc(__builtin_return_address(0));
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t n) {
  hmpc_count_malloc(__builtin_return_address(0));
  return __libc_realloc(p, n);
}
void free(void* p) { __libc_free(p); }
int posix_memalign(void** out, std::size_t alignment, std::size_t n) {
  hmpc_count_malloc(__builtin_return_address(0));
  void* p = __libc_memalign(alignment, n);
  if (!p) return 12;  // ENOMEM
  *out = p;
  return 0;
}
void* aligned_alloc(std::size_t alignment, std::size_t n) {
  hmpc_count_malloc(__builtin_return_address(0));
  return __libc_memalign(alignment, n);
}
void* memalign(std::size_t alignment, std::size_t n) {
  hmpc_count_malloc(__builtin_return_address(0));
  return __libc_memalign(alignment, n);
}
}
#define HMPC_RAW_MALLOC(n) __libc_malloc(n)
#define HMPC_RAW_MEMALIGN(a, n) __libc_memalign(a, n)
#define HMPC_RAW_FREE(p) __libc_free(p)
#else
#define HMPC_RAW_MALLOC(n) std::malloc(n)
#define HMPC_RAW_MEMALIGN(a, n) std::aligned_alloc(a, ((n) + (a)-1) & ~((a)-1))
#define HMPC_RAW_FREE(p) std::free(p)
#endif

void* operator new(std::size_t n) {
  if (hmpc::testing::g_counting.load(std::memory_order_relaxed))
    hmpc::testing::g_allocations.fetch_add(1);
  if (void* p = HMPC_RAW_MALLOC(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void* operator new(std::size_t n, std::align_val_t a) {
  if (hmpc::testing::g_counting.load(std::memory_order_relaxed))
    hmpc::testing::g_allocations.fetch_add(1);
  const auto al = static_cast<std::size_t>(a);
  if (void* p = HMPC_RAW_MEMALIGN(al, n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n, std::align_val_t a) { return operator new(n, a); }
void operator delete(void* p) noexcept { HMPC_RAW_FREE(p); }
void operator delete[](void* p) noexcept { HMPC_RAW_FREE(p); }
void operator delete(void* p, std::size_t) noexcept { HMPC_RAW_FREE(p); }
void operator delete[](void* p, std::size_t) noexcept { HMPC_RAW_FREE(p); }
void operator delete(void* p, std::align_val_t) noexcept { HMPC_RAW_FREE(p); }
void operator delete[](void* p, std::align_val_t) noexcept { HMPC_RAW_FREE(p); }
