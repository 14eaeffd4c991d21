#pragma once
/// \file compare.hpp
/// Every robot with every controller on one task (the paper's section
/// IV-A; `hmpc compare`). The io layer gives each runner its settings
/// (tuned_runner_settings, hmpc/io/settings_file.hpp), names the run
/// directories (robot_dirs) and writes the results (write_run per run,
/// compare_summary_json for the whole; hmpc/io/run_files.hpp).
#include <functional>
#include <string>
#include <vector>

#include "hmpc/eval/run.hpp"

namespace hmpc {

/// One runner's settings in a comparison and where they came from.
struct RunnerSettings {
  ControllerSettings settings;
  std::string tuned_file;  ///< the tuned file applied ("" = none: untuned; tuned_runner_settings)
};

struct CompareOptions {
  std::vector<RobotModel> robots;
  TaskSpec task;
  /// What runs on each robot, by set_runner() name ("hmpc", "mpc", "hqp",
  /// "oracle"), each once.
  std::vector<std::string> runners = {"hmpc", "mpc", "hqp"};
  /// Each runner's settings (the same order as runners).
  std::vector<RunnerSettings> settings;
  /// The plant, disturbances, backend, tolerances, stop flag of every run
  /// (its controller and settings are set per run).
  RunOptions run;
  /// Names the options in errors ("hmpc compare" on the CLI).
  std::string who = "hmpc compare";
};

/// One run of a comparison, as run_compare() hands it over.
struct CompareRun {
  std::size_t robot = 0;  ///< index into CompareOptions::robots
  std::string runner;
  RunResult result;
};

/// What a comparison keeps of its runs (their logs went to the callback).
struct CompareResult {
  struct Entry {
    std::size_t robot = 0;  ///< index into CompareOptions::robots
    std::string runner;
    RunSummary summary;
  };
  std::vector<Entry> runs;  ///< robot-major, in CompareOptions' order
};

/// Each runner known to set_runner() and given once: InputError(`who`,
/// "--controllers", ...) otherwise.
void check_runners(const std::vector<std::string>& runners, const std::string& who);

/// Everything run_compare() checks before it runs: check_runners(), the
/// settings' count, and check_run() of every robot x runner. Throws InputError /
/// std::invalid_argument (exit 2 on the CLI).
void check_compare(const CompareOptions& options);

/// Every robot x runner, robot-major; `on_run` (may be empty) gets each run
/// as it ends (the CLI writes its files and prints its line), then the run's
/// log is dropped. Stops early (RunSummary::interrupted, no more runs) when
/// options.run.stop is set.
CompareResult run_compare(const CompareOptions& options,
                          const std::function<void(const CompareRun&)>& on_run = {});

}  // namespace hmpc
