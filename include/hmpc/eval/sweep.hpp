#pragma once
/// \file sweep.hpp
/// Random modular arms on one task (`hmpc sweep`): every arm of a seed run
/// with one controller, optionally classified against the oracle, and the
/// soak test of one arm on a task repeated for a long time (`hmpc sweep
/// --long`). The io layer writes the results (hmpc/io/results.hpp).
#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "hmpc/eval/metrics.hpp"
#include "hmpc/eval/run.hpp"
#include "hmpc/robot/random_arm.hpp"

namespace hmpc {

/// The range of RandomArmOptions::dof_min / dof_max a sweep takes (active
/// modules): fewer than 3 joints cannot move the end effector along 3
/// position directions.
inline constexpr int kMinSweepDof = 3, kMaxSweepDof = 12;

struct SweepOptions {
  std::uint64_t seed = 1;
  /// Arm i depends only on (seed, i), so a subset re-runs chosen arms of a
  /// larger sweep exactly. Each in [0, 100000), distinct, at least one.
  std::vector<int> indices;
  RandomArmOptions arms;  ///< dof_min, dof_max in [kMinSweepDof, kMaxSweepDof]
  /// The task of every arm; empty: the spiral scaled to each arm's reach
  /// (make_spiral_task_for_reach).
  std::optional<TaskSpec> task;
  /// Without `task`: the scaled spiral's speed (time_scaled), in (0, 100].
  double speed = 1.0;
  /// What runs on every arm (a controller: not the oracle); its
  /// disturbances' seed is the sweep's seed.
  RunOptions run;
  /// Run the oracle on every arm the controller does not complete: "lost"
  /// when the oracle completes it (a better controller could have),
  /// "infeasible" when it does not (docs/oracle.md). Kinematic plant only.
  bool oracle = false;
  std::string who = "hmpc sweep";  ///< names the options in errors
};

/// How an arm ended: "completed", "not_completed" (without the oracle),
/// "lost" (the oracle completes it) or "infeasible" (it does not either).
struct SweepArm {
  int index = 0;
  std::string name;  ///< "arm_INDEX"
  RandomArm arm;
  RunSummary summary;
  RunDiagnosis diagnosis;
  std::string cls;
  std::optional<RunSummary> oracle;  ///< the oracle's run, when it ran
};

struct SweepResult {
  std::vector<SweepArm> arms;  ///< in the order of SweepOptions::indices
  int completed = 0, ran_to_end = 0, fallbacks = 0, lost = 0, infeasible = 0;
  long long violations = 0;
  std::array<int, static_cast<int>(FallbackReason::Count)> fallback_reasons{};
  /// Over the arms: each arm's median and max position error norm (m), its
  /// solve time's p99 and max (us; wall clock).
  Stats per_arm_median_error, per_arm_max_error, per_arm_p99_us, per_arm_max_us;
  /// Over the arms: each arm's step-time p99 and max divided by its own
  /// median (how far its worst steps lie above its typical one), and its
  /// deadline misses (RunSummary::deadline_misses), summed.
  Stats per_arm_p99_ratio, per_arm_max_ratio;
  long long deadline_misses = 0;
  /// The arms of the slowest single steps, slowest first (at most 5): index, us.
  std::vector<std::pair<int, double>> slowest;
  bool interrupted = false;  ///< RunOptions::stop ended it: `arms` holds the arms done
};

/// Everything run_sweep() checks before it runs (InputError naming
/// `options.who` and the flag, std::invalid_argument from the run's
/// checks): the indices, the DoF range, the task's step count, the first
/// arm's run (and the oracle's, with `oracle`).
void check_sweep(const SweepOptions& options);

/// Every arm of the seed, in order; `on_arm` (may be empty) gets each as it
/// ends (the CLI prints it). Stops early when options.run.stop is set.
SweepResult run_sweep(const SweepOptions& options,
                      const std::function<void(const SweepArm&)>& on_arm = {});

/// The soak test: `robot` on the default spiral repeated for `steps`
/// control steps (each lap closed by a rest-to-rest segment back to its
/// start), so that every lap starts where the last ended.
struct LongRunOptions {
  long long steps = 1000000;  ///< in [1000, 1e8]
  RunOptions run;
  std::string who = "hmpc sweep";  ///< names the options in errors ("--long")
};

struct LongRunResult {
  std::string robot, controller, plant;
  std::string servo;       ///< servo_name(): none | ideal | module
  long long steps = 0;     ///< run (fewer when it ended early)
  double dt = 0;           ///< s
  double task_period = 0;  ///< one lap of the repeated task, s
  /// Resident memory, KiB: at the start, after each tenth of the run, at the end.
  double rss_start = 0, rss_end = 0;
  std::vector<double> rss_blocks;
  /// The steps of the first and the last window (window steps each, at most
  /// 1e5): solve time median (us) and position error median (m).
  long long window = 0;
  double first_solve_median = 0, last_solve_median = 0;
  double first_error_median = 0, last_error_median = 0;
  double worst_error = 0;  ///< m, over the run
  long long violations = 0, fallbacks = 0, rejected = 0;
  bool interrupted = false;
};

/// Per tenth of the run: steps so far, RSS (KiB), that tenth's solve median
/// (us), violations and fallbacks so far.
using LongRunProgress = std::function<void(long long, double, double, long long, long long)>;

/// Throws InputError / std::invalid_argument before anything runs.
void check_long_run(const RobotModel& robot, const LongRunOptions& options);
LongRunResult run_long(const RobotModel& robot, const LongRunOptions& options,
                       const LongRunProgress& progress = {});

}  // namespace hmpc
