#pragma once
// Shared by the subcommands of the hmpc CLI (apps/cmd_*.cpp).
#include <CLI/CLI.hpp>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "hmpc/control/settings.hpp"
#include "hmpc/eval/run.hpp"
#include "hmpc/io/run_files.hpp"
#include "hmpc/io/settings_file.hpp"
#include "hmpc/io/task_file.hpp"

namespace hmpc::cli {

namespace fs = std::filesystem;

/// A shipped file (robots/..., tasks/..., python/...): as given when it
/// exists, else relative to the source tree the binary was built from.
fs::path shipped(const fs::path& p);
/// Throw InputError (field --out) unless `dir` can be created and written.
void check_writable_dir(const fs::path& dir);
/// Defaults, or defaults overridden by a settings YAML.
ControllerSettings settings_from(const std::string& file);
/// `--qp-backend NAME` on `cmd` into `target` (default: the library's, RunOptions{}.backend);
/// parse it with qp_backend_from_string (std::invalid_argument = exit 2).
void add_qp_backend_option(CLI::App* cmd, std::string& target);
/// One line per run, for progress and summaries.
void print_summary_line(const RunSummary& s);

/// A subcommand: its CLI11 node and what runs when it was chosen (returns
/// the exit status; may throw InputError / std::invalid_argument = exit 2).
struct Command {
  CLI::App* app;
  std::function<int()> run;
};

// One registration function per subcommand (apps/cmd_<name>.cpp).
Command add_run_command(CLI::App& app);
Command add_compare_command(CLI::App& app);
Command add_urdf_command(CLI::App& app);
Command add_robots_command(CLI::App& app);
Command add_bench_command(CLI::App& app);
Command add_sweep_command(CLI::App& app);

}  // namespace hmpc::cli
