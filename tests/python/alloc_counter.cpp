// LD_PRELOAD library for tests/python/test_runtime.py: the allocation
// counter of the C++ tests (support/counting_new.hpp: operator new and the
// malloc family replaced), preloaded so that it comes first in the global
// symbol scope and counts for the whole process. Python and numpy allocate
// through malloc too: a malloc counts only when called from the C++ side
// (the extension and the libraries behind it). Read from Python with ctypes.
#include <dlfcn.h>

#include <cstring>

#include "support/counting_new.hpp"

namespace {
/// The extension module and hmpc's libraries.
bool cxx_side(const void* caller) {
  Dl_info info{};
  if (dladdr(caller, &info) == 0 || info.dli_fname == nullptr) return false;
  for (const char* lib : {"_hmpc", "libhmpc", "libpinocchio", "libmujoco", "libqpOASES",
                          "libproxsuite", "libyaml-cpp", "libstdc++"})
    if (std::strstr(info.dli_fname, lib)) return true;
  return false;
}
}  // namespace

extern "C" {
/// Zero the count and start counting.
void hmpc_alloc_counter_start() {
  hmpc::testing::g_malloc_filter = cxx_side;
  hmpc::testing::g_allocations = 0;
  hmpc::testing::g_counting = true;
}
/// Stop counting; the allocations since start.
long hmpc_alloc_counter_stop() {
  hmpc::testing::g_counting = false;
  return hmpc::testing::g_allocations.load();
}
}
