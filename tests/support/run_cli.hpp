#pragma once
// Runs the hmpc CLI (HMPC_CLI, set by tests/CMakeLists.txt) for tests.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <system_error>
#include <thread>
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

/// A CLI process started with an argument vector (no shell: the arguments
/// reach hmpc exactly as given), its stdout and stderr in temp files.
struct Spawned {
  pid_t pid = -1;
  std::filesystem::path out, err;
};

inline Spawned spawn_cli(const std::vector<std::string>& args, const std::string& tag) {
  Spawned s;
  s.out = temp_path(tag + "_spawn_stdout.txt");
  s.err = temp_path(tag + "_spawn_stderr.txt");
  std::vector<std::string> argv = {HMPC_CLI};
  argv.insert(argv.end(), args.begin(), args.end());
  std::vector<char*> c;
  for (auto& a : argv) c.push_back(a.data());
  c.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, s.out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&fa, 2, s.err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (posix_spawn(&s.pid, c[0], &fa, nullptr, c.data(), environ) != 0) s.pid = -1;
  posix_spawn_file_actions_destroy(&fa);
  return s;
}

/// Wait for `s` at most `timeout_s` seconds (then it is killed: a hang is a
/// failure, reported as -2). Returns the exit status, 128 + N when killed by
/// signal N. Reads its output into *out / *err when given.
inline int wait_cli(const Spawned& s, double timeout_s, std::string* out = nullptr,
                    std::string* err = nullptr) {
  if (s.pid < 0) return -1;
  int status = 0, rc = -2;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  for (;;) {
    const pid_t r = waitpid(s.pid, &status, WNOHANG);
    if (r == s.pid) {
      rc = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      break;
    }
    if (std::chrono::steady_clock::now() > deadline) {
      kill(s.pid, SIGKILL);
      waitpid(s.pid, &status, 0);
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));  // polling, not a timing assertion
  }
  auto slurp = [](const std::filesystem::path& p) {
    std::ifstream f(p);
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
  };
  if (out) *out = slurp(s.out);
  if (err) *err = slurp(s.err);
  return rc;
}

/// spawn_cli + wait_cli.
inline int run_cli_argv(const std::vector<std::string>& args, std::string* out, std::string* err,
                        const std::string& tag, double timeout_s = 300) {
  return wait_cli(spawn_cli(args, tag), timeout_s, out, err);
}

}  // namespace hmpc::testing
