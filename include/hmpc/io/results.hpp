#pragma once
/// \file results.hpp
/// The files of the commands that run many closed loops: a comparison's
/// top-level summary.json (hmpc/eval/compare.hpp), a sweep's summary.json
/// and the soak test's long.json (hmpc/eval/sweep.hpp), as JSON text; and
/// the run directories of a comparison. Every run's own files are
/// run_files.hpp's.
#include <string>
#include <vector>

#include "hmpc/eval/compare.hpp"
#include "hmpc/eval/reach_out.hpp"
#include "hmpc/eval/sweep.hpp"
#include "hmpc/eval/tune.hpp"

namespace hmpc {

/// The run directory of each robot of a comparison (safe_file_name of its
/// name), in order. Throws InputError naming the robot file's `name` line
/// when two robots would share one.
std::vector<std::string> robot_dirs(const std::vector<RobotModel>& robots);

/// A comparison's summary.json: the task, plant, robots, controllers, each
/// runner's tuned file (null: untuned) and every run (robot, controller,
/// dir DIRS[robot]/RUNNER, its summary), in run order.
std::string compare_summary_json(const CompareOptions& options, const CompareResult& result,
                                 const std::vector<std::string>& dirs);

/// What a sweep's summary.json says of how it was run (the CLI's flags).
struct SweepEcho {
  bool indices_given = false;  ///< --arms (the indices are listed) rather than --count
  bool symmetric_limits = false;
};
/// A sweep's summary.json: its options, the counts, the per-arm statistics,
/// every arm (modules, home, limits, class, errors, diagnosis, the
/// oracle's run) and the wall-clock timing apart.
std::string sweep_summary_json(const SweepOptions& options, const SweepResult& result,
                               const SweepEcho& echo);

/// `hmpc robots --out`'s NAME.json: name, the robot file, dof, home (and whether the home
/// rule chose it), the position limits, the end effector's position at
/// home, reach, the position rows' manipulability and smallest singular
/// value and the 6-D one, and the chain's points at home (for
/// python/skeleton.py).
std::string robot_info_json(const RobotModel& model);

/// The task file of make_reach_out(model, options) (`hmpc robots
/// --reach-out`): the waypoint form, frame start, with a comment header
/// giving the robot, the direction, the distance, sigma at home and at the
/// far point and why the walk stopped.
std::string reach_out_task_yaml(const ReachOut& reach, const RobotModel& model,
                                const ReachOutOptions& options);

/// The soak test's long.json.
std::string long_run_json(const LongRunResult& result);

/// hmpc tune's tune.json: the controller, `command` (the line that
/// reproduces it), seed, budget, the conditions every case ran under
/// (`options`' plant, servo, disturbances and whether the controller was
/// told of them; each case's seed is in its label), objective, parameters,
/// the start point's and the best candidate's values, the start and tuned
/// summaries and case scores on the training cases and, when there are
/// held-out cases, on them, and the whole history.
std::string tune_json(const TuneResult& result, const TuneSettings& settings,
                      const std::vector<TuneCase>& train, const std::vector<TuneCase>& holdout,
                      const HoldoutScores& holdout_scores, const RunOptions& options,
                      const std::string& command);

/// hmpc tune's settings.yaml: the searched fields of the best candidate
/// (settings.significant_digits), then every other field the base sets
/// away from ControllerSettings{}, so that load_controller_settings of the
/// file over the defaults gives the best candidate (over another base it
/// need not: a base field equal to its default is not written); a comment
/// header names `command`.
std::string tuned_settings_yaml(const TuneResult& result, const TuneSettings& settings,
                                const std::string& command);

}  // namespace hmpc
