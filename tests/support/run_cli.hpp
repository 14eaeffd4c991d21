#pragma once
// Runs the hmpc CLI (HMPC_CLI, set by tests/CMakeLists.txt) for tests.
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace hmpc::testing {

/// Run `hmpc ARGS`; stdout+stderr go to a temp file named after `tag` (one
/// per test binary, so ctest -j does not mix them) and into *output.
/// Returns the exit status (-1 if it did not exit normally).
inline int run_cli(const std::string& args, std::string* output, const std::string& tag) {
  const auto log = std::filesystem::temp_directory_path() / ("hmpc_" + tag + "_test_output.txt");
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

/// An empty (removed) temp path `hmpc_<tag>_<name>`.
inline std::filesystem::path fresh_temp_dir(const std::string& tag, const std::string& name) {
  const auto d = std::filesystem::temp_directory_path() / ("hmpc_" + tag + "_" + name);
  std::filesystem::remove_all(d);
  return d;
}

}  // namespace hmpc::testing
