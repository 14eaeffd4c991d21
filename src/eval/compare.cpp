#include "hmpc/eval/compare.hpp"

#include <stdexcept>

namespace hmpc {

namespace {

/// The options of one robot x runner run.
RunOptions run_options(const CompareOptions& o, std::size_t runner) {
  RunOptions opt = o.run;
  set_runner(opt, o.runners[runner]);
  opt.settings = o.settings[runner].settings;
  return opt;
}

}  // namespace

void check_runners(const std::vector<std::string>& runners, const std::string& who) {
  for (std::size_t i = 0; i < runners.size(); ++i) {
    RunOptions probe;
    try {
      set_runner(probe, runners[i]);
    } catch (const std::invalid_argument& e) {
      throw InputError(who, "--controllers", e.what());
    }
    for (std::size_t k = 0; k < i; ++k)
      if (runners[k] == runners[i])
        throw InputError(
            who, "--controllers",
            "'" + runners[i] + "' is given twice; each controller runs once per robot");
  }
}

void check_compare(const CompareOptions& o) {
  check_runners(o.runners, o.who);
  if (o.settings.size() != o.runners.size())
    throw std::invalid_argument("check_compare: settings must have one entry per runner");
  for (const RobotModel& m : o.robots)
    for (std::size_t c = 0; c < o.runners.size(); ++c) check_run(m, o.task, run_options(o, c));
}

CompareResult run_compare(const CompareOptions& o,
                          const std::function<void(const CompareRun&)>& on_run) {
  check_compare(o);
  CompareResult result;
  for (std::size_t i = 0; i < o.robots.size(); ++i)
    for (std::size_t c = 0; c < o.runners.size(); ++c) {
      CompareRun run;
      run.robot = i;
      run.runner = o.runners[c];
      run.result = run_closed_loop(o.robots[i], o.task, run_options(o, c));
      if (run.result.summary.interrupted) return result;
      if (on_run) on_run(run);
      result.runs.push_back({i, run.runner, run.result.summary});
    }
  return result;
}

}  // namespace hmpc
