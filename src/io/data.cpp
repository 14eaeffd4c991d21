// Run-time lookup of the shipped data and of package:// roots (hmpc/io/data.hpp).
#include "hmpc/io/data.hpp"

#include <dlfcn.h>
#include <link.h>

#include <algorithm>
#include <cstdlib>
#include <string>
#include <string_view>
#include <system_error>

namespace fs = std::filesystem;

#ifndef HMPC_LIB_TO_DATA
#define HMPC_LIB_TO_DATA "../share/hmpc"  // set by CMakeLists.txt from GNUInstallDirs
#endif

namespace hmpc {
namespace {

bool is_dir_quietly(const fs::path& p) {
  std::error_code ec;
  return fs::is_directory(p, ec) && !ec;
}

bool exists_quietly(const fs::path& p) {
  std::error_code ec;
  return fs::exists(p, ec) && !ec;
}

/// The folder of the binary (shared library or executable) holding this
/// code; empty if the loader cannot tell.
fs::path own_binary_dir() {
  Dl_info info{};
  link_map* map = nullptr;
  if (dladdr1(reinterpret_cast<const void*>(&own_binary_dir), &info, reinterpret_cast<void**>(&map),
              RTLD_DL_LINKMAP) == 0)
    return {};
  std::error_code ec;
  fs::path file;
  if (map && map->l_name && *map->l_name)
    file = map->l_name;  // a shared library, by the path it was loaded from
  else
    file = fs::read_symlink("/proc/self/exe", ec);  // the executable (a static hmpc)
  if (ec || file.empty()) return {};
  // Absolute, with the install's symlinks kept (a symlinked prefix stays
  // what the user chose).
  file = fs::absolute(file, ec);
  if (ec) return {};
  return file.parent_path();
}

/// PREFIX of a loaded PREFIX/lib/libpinocchio_*.so; empty if none is loaded.
fs::path pinocchio_prefix() {
  fs::path found;
  dl_iterate_phdr(
      [](dl_phdr_info* info, std::size_t, void* data) -> int {
        if (!info->dlpi_name || !*info->dlpi_name) return 0;
        const fs::path lib(info->dlpi_name);
        const std::string name = lib.filename().string();
        if (name.rfind("libpinocchio_", 0) != 0) return 0;
        *static_cast<fs::path*>(data) = lib.parent_path().parent_path();
        return 1;
      },
      &found);
  return found;
}

}  // namespace

fs::path data_dir() {
  if (const char* env = std::getenv("HMPC_DATA_DIR"); env && *env) return fs::path(env);
  const fs::path dir = own_binary_dir();
  if (dir.empty()) return {};
  for (const char* rel : {HMPC_LIB_TO_DATA, "../share/hmpc", "share/hmpc"}) {
    const fs::path p = (dir / rel).lexically_normal();
    if (is_dir_quietly(p)) return p;
  }
  return {};
}

fs::path shipped_path(const fs::path& rel) {
  if (rel.empty() || rel.is_absolute() || exists_quietly(rel)) return rel;
  const fs::path data = data_dir();
  if (data.empty()) return rel;
  const fs::path alt = data / rel;
  return exists_quietly(alt) ? alt : rel;
}

std::vector<fs::path> package_roots() {
  std::vector<fs::path> roots;
  if (const char* env = std::getenv("HMPC_PACKAGE_PATH")) {
    const std::string_view s(env);
    std::size_t begin = 0;
    while (begin <= s.size()) {
      const std::size_t end = std::min(s.find(':', begin), s.size());
      if (end > begin) roots.emplace_back(std::string(s.substr(begin, end - begin)));
      begin = end + 1;
    }
  }
  if (const fs::path prefix = pinocchio_prefix(); !prefix.empty()) {
    roots.push_back(prefix / "share" / "example-robot-data" / "robots");
    roots.push_back(prefix / "share");
  }
  return roots;
}

}  // namespace hmpc
