#pragma once
// Runs the hmpc CLI (HMPC_CLI, set by tests/CMakeLists.txt) for tests.
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

namespace hmpc::testing {

/// The temp paths this process handed out, removed when it exits.
struct TempPaths {
  std::vector<std::filesystem::path> paths;
  ~TempPaths() {
    std::error_code ec;
    for (const auto& p : paths) std::filesystem::remove_all(p, ec);
  }
};
inline TempPaths& temp_paths() {
  static TempPaths t;
  return t;
}

/// A temp path unique to this process (two test runs on one machine, a CI
/// job and a developer's, must not write each other's files), removed at
/// exit.
inline std::filesystem::path temp_path(const std::string& name) {
  const auto p =
      std::filesystem::temp_directory_path() / ("hmpc_" + std::to_string(::getpid()) + "_" + name);
  auto& v = temp_paths().paths;
  if (std::find(v.begin(), v.end(), p) == v.end()) v.push_back(p);
  return p;
}

/// Run `hmpc ARGS`; stdout+stderr go to a temp file named after `tag` (one
/// per test binary, so ctest -j does not mix them) and into *output.
/// Returns the exit status (-1 if it did not exit normally).
inline int run_cli(const std::string& args, std::string* output, const std::string& tag) {
  const auto log = temp_path(tag + "_test_output.txt");
  const std::string cmd = std::string(HMPC_CLI) + " " + args + " > " + log.string() + " 2>&1";
  const int rc = std::system(cmd.c_str());
  if (output) {
    std::ifstream f(log);
    std::stringstream ss;
    ss << f.rdbuf();
    *output = ss.str();
  }
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

/// An empty (removed) temp path `hmpc_<pid>_<tag>_<name>`.
inline std::filesystem::path fresh_temp_dir(const std::string& tag, const std::string& name) {
  const auto d = temp_path(tag + "_" + name);
  std::filesystem::remove_all(d);
  return d;
}

}  // namespace hmpc::testing
