#pragma once
/// \file task_file.hpp
/// Task files (YAML, docs/tasks.md): `spiral:`, `waypoints:` or `phases:`.
/// The io layer parses and checks them, with lines, and builds the TaskSpec
/// through the task layer's constructors (make_spiral_trajectory,
/// make_waypoint_trajectory, make_phased_task).
#include <cstddef>
#include <filesystem>
#include <string>

#include "hmpc/task/trajectory.hpp"

namespace hmpc {

/// What a task file may hold, checked before the lists are parsed
/// (docs/errors.md). The length of a run is bounded by kMaxRunSteps
/// (hmpc/eval/run.hpp), which needs the control period as well.
struct TaskFileLimits {
  static constexpr std::size_t max_bytes = std::size_t{4} << 20;
  static constexpr std::size_t max_waypoints = 10000;  ///< in `waypoints:`, or over all phases
  static constexpr std::size_t max_phases = 1000;
};

/// Parse a task YAML. Throws InputError naming file, field and line: also
/// for a file that is not a regular file, is over TaskFileLimits::max_bytes
/// or holds more than one YAML document.
TaskSpec load_task(const std::filesystem::path& yaml_file);

/// Same, from YAML text; `source` names the text in errors and
/// TaskSpec::source (and gives the default name, its stem). For tests and
/// fuzzing.
TaskSpec parse_task(const std::string& yaml_text, const std::filesystem::path& source);

}  // namespace hmpc
