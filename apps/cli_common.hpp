#pragma once
// Shared by the subcommands of the hmpc CLI (apps/cmd_*.cpp).
#include <CLI/CLI.hpp>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "hmpc/control/settings.hpp"
#include "hmpc/eval/run.hpp"
#include "hmpc/io/data.hpp"
#include "hmpc/io/output.hpp"
#include "hmpc/io/run_files.hpp"
#include "hmpc/io/settings_file.hpp"
#include "hmpc/io/task_file.hpp"

namespace hmpc::cli {

namespace fs = std::filesystem;

/// The settings of `preset` ("" = default), overridden by a settings YAML
/// (`file`, "" = none). A file whose own `preset:` differs from a given
/// `--preset` is an InputError naming both.
ControllerSettings settings_from(const std::string& file, const std::string& preset = "");
/// `--preset NAME` (default | paper) on `cmd` into `target`.
void add_preset_option(CLI::App* cmd, std::string& target);
/// `--out DIR` (or another output flag, `name`) on `cmd` into `target`. An
/// empty value is refused at parsing (exit 2): it would read as "no
/// output", which a command with an optional --out takes when the flag is
/// absent, not when it is given empty.
CLI::Option* add_out_option(CLI::App* cmd, std::string& target, const std::string& help,
                            const std::string& name = "--out");
/// Refuse (InputError, exit 2) before any work when one of `files` may not
/// be written (check_output_file: a special file or an input is there).
void check_outputs(const std::vector<fs::path>& files, const std::string& flag = "--out");
/// `--qp-backend NAME` on `cmd` into `target` (default: the library's, RunOptions{}.backend);
/// parse it with qp_backend_from_string (std::invalid_argument = exit 2).
void add_qp_backend_option(CLI::App* cmd, std::string& target);
/// `--speed S` on `cmd` into `target`: the task runs S times faster than
/// its file (time_scaled); 1 = as written.
void add_speed_option(CLI::App* cmd, double& target);
/// `task` at `speed` (time_scaled); a refusal names `command` and --speed.
TaskSpec at_speed(const std::string& command, const TaskSpec& task, double speed);
/// One line per run, for progress and summaries.
void print_summary_line(const RunSummary& s);

/// Largest measurement noise the CLI takes (standard deviations): a noise
/// of a radian swamps any arm's motion, and larger values only make the
/// measured state non-finite.
inline constexpr double kMaxPositionNoise = 1.0;   ///< rad
inline constexpr double kMaxVelocityNoise = 10.0;  ///< rad/s
/// The plant and its disturbances, as flags: --plant, --servo, --delay,
/// --noise-q, --noise-v, --model-error, --payload, --seed, --uninformed.
struct PlantArgs {
  std::string plant = "kinematic";
  std::string servo = "ideal";  ///< the mujoco plant's joint layer: ideal | module
  PlantOptions disturbances;
  bool uninformed = false;
};
/// with_seed: also --seed (a command with a seed of its own passes false
/// and sets disturbances.seed itself).
void add_plant_options(CLI::App* cmd, PlantArgs& target, bool with_seed = true);
/// Checks the flags (InputError naming `command` and the flag) and sets
/// RunOptions::plant, servo.profile, disturbances and inform_controller.
void apply_plant_options(const std::string& command, const PlantArgs& args, RunOptions& opt);

/// This process's stop request: 0, or SIGINT / SIGTERM once
/// install_stop_handlers() ran and one arrived. Passed to the run loops
/// (RunOptions::stop) and the writers, which end early and leave no
/// partial file; main() then exits with 128 + the signal.
StopFlag& stop_flag();
void install_stop_handlers();

/// Run a helper program with the argument vector `argv` (argv[0] searched
/// in PATH when it has no '/'; no shell: nothing in the arguments is
/// interpreted), the environment plus `env` ("NAME=value"). Waits for it; a
/// stop request terminates it (SIGTERM) and throws Interrupted. Returns its
/// exit status, -1 when it could not be started or did not exit.
int run_program(const std::vector<std::string>& argv, const std::vector<std::string>& env);

/// Run the shipped Python driver `script` (relative to the data directory,
/// e.g. "python/benchmark.py") with the .venv's Python, as `command` (for
/// its messages, e.g. "hmpc benchmark"): argv = python, script, --hmpc THIS
/// EXECUTABLE, then `args`; the environment plus MPLBACKEND=Agg and `env`.
/// Returns the driver's exit status, or 1 with a one-line internal error
/// when the .venv or the script is missing or the driver did not exit.
int run_driver(const std::string& command, const std::string& script,
               const std::vector<std::string>& args, const std::vector<std::string>& env = {});

/// A subcommand: its CLI11 node and what runs when it was chosen (returns
/// the exit status; may throw InputError / std::invalid_argument = exit 2,
/// WriteError = exit 1, Interrupted = 128 + signal).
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
Command add_tune_command(CLI::App& app);
Command add_settings_command(CLI::App& app);
Command add_view_command(CLI::App& app);
Command add_benchmark_command(CLI::App& app);
Command add_design_command(CLI::App& app);

/// The robot manifest of python/view.py (JSON text): hmpc::package_roots()
/// and, per model, its name, robot file, URDF text and path, ee frame,
/// controlled joints (log order) and locked joints with their positions.
std::string robot_manifest(const std::vector<RobotModel>& models);
/// The 3-D replay page(s) of the run or compare directory `dir`
/// (python/view.py; docs/viewer.md), the runs' robots found among `models`
/// by name; `robot` picks one robot of a compare directory, `out` names the
/// page ("" = the defaults: DIR/view.html, DIR/view_ROBOT.html). Returns 0
/// when written, 2 when a run cannot be replayed (the script printed which
/// file), 1 when there is no .venv or the script failed.
int write_views(const fs::path& dir, const std::vector<RobotModel>& models,
                const std::string& robot, const std::string& out);

}  // namespace hmpc::cli
