// LD_PRELOAD library for tests/python/test_allocations.py: replaces the
// global operator new/delete of the whole process (preloaded, it comes first
// in the global symbol scope, before libstdc++), so that every C++
// allocation (hmpc, nanobind, the extension) is counted while counting is
// on. Python's own allocations (PyMem, numpy) do not go through operator new
// and are not counted. The C functions are read from Python with ctypes.
#include <dlfcn.h>

#include <atomic>
#include <cstdlib>
#include <cstring>
#include <new>

// glibc's own allocator, under the names it exports for interposers.
extern "C" void* __libc_malloc(std::size_t);
extern "C" void* __libc_calloc(std::size_t, std::size_t);
extern "C" void* __libc_realloc(void*, std::size_t);
extern "C" void* __libc_memalign(std::size_t, std::size_t);
extern "C" void __libc_free(void*);

namespace {
std::atomic<long> g_count{0}, g_malloc_count{0}, g_other_malloc_count{0};
std::atomic<bool> g_on{false};
/// The C++ side: the extension module and the libraries behind it (the
/// interpreter and numpy allocate through malloc too; they are counted
/// apart).
bool cxx_side(const void* caller) {
  Dl_info info{};
  if (dladdr(caller, &info) == 0 || info.dli_fname == nullptr) return false;
  for (const char* lib : {"_hmpc", "libhmpc", "libpinocchio", "libmujoco", "libqpOASES",
                          "libproxsuite", "libyaml-cpp", "libstdc++"})
    if (std::strstr(info.dli_fname, lib)) return true;
  return false;
}
#define count_malloc()                           \
  do {                                           \
    if (g_on.load(std::memory_order_relaxed)) {  \
      if (cxx_side(__builtin_return_address(0))) \
        g_malloc_count.fetch_add(1);             \
      else                                       \
        g_other_malloc_count.fetch_add(1);       \
    }                                            \
  } while (0)
void* counted(std::size_t n) {
  if (g_on.load(std::memory_order_relaxed)) g_count.fetch_add(1);
  if (void* p = __libc_malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* counted_aligned(std::size_t n, std::align_val_t a) {
  if (g_on.load(std::memory_order_relaxed)) g_count.fetch_add(1);
  if (void* p = __libc_memalign(static_cast<std::size_t>(a), n ? n : 1)) return p;
  throw std::bad_alloc();
}
}  // namespace

// malloc and friends of the whole process (Eigen's heap matrices come from
// malloc, not operator new): counted separately, since the interpreter
// allocates through them too.
extern "C" {
void* malloc(std::size_t n) {
  count_malloc();
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t size) {
  count_malloc();
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t n) {
  count_malloc();
  return __libc_realloc(p, n);
}
void free(void* p) { __libc_free(p); }
int posix_memalign(void** out, std::size_t alignment, std::size_t n) {
  count_malloc();
  void* p = __libc_memalign(alignment, n);
  if (!p) return 12;  // ENOMEM
  *out = p;
  return 0;
}
void* aligned_alloc(std::size_t alignment, std::size_t n) {
  count_malloc();
  return __libc_memalign(alignment, n);
}
void* memalign(std::size_t alignment, std::size_t n) {
  count_malloc();
  return __libc_memalign(alignment, n);
}
}

extern "C" {
/// Zero the counts and start counting.
void hmpc_alloc_counter_start() {
  g_count = 0;
  g_malloc_count = 0;
  g_other_malloc_count = 0;
  g_on = true;
}
/// Stop counting; the operator new calls since start.
long hmpc_alloc_counter_stop() {
  g_on = false;
  return g_count.load();
}
/// The malloc-family calls of the last counting window made from the C++
/// side (the extension and hmpc's libraries), and from anywhere else.
long hmpc_alloc_counter_mallocs() { return g_malloc_count.load(); }
long hmpc_alloc_counter_other_mallocs() { return g_other_malloc_count.load(); }
}

#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t n) { return counted(n); }
void* operator new[](std::size_t n) { return counted(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  try {
    return counted(n);
  } catch (...) {
    return nullptr;
  }
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  return operator new(n, std::nothrow);
}
void* operator new(std::size_t n, std::align_val_t a) { return counted_aligned(n, a); }
void* operator new[](std::size_t n, std::align_val_t a) { return counted_aligned(n, a); }
void operator delete(void* p) noexcept { __libc_free(p); }
void operator delete[](void* p) noexcept { __libc_free(p); }
void operator delete(void* p, std::size_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::size_t) noexcept { __libc_free(p); }
void operator delete(void* p, std::align_val_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { __libc_free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { __libc_free(p); }
