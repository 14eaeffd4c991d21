#pragma once
/// \file task_file.hpp
/// Task files (YAML, docs/tasks.md): `spiral:`, `waypoints:` or `phases:`.
/// The io layer parses and checks them, with lines, and builds the TaskSpec
/// through the task layer's constructors (make_spiral_trajectory,
/// make_waypoint_trajectory, make_phased_task).
#include <filesystem>
#include <string>

#include "hmpc/task/trajectory.hpp"

namespace hmpc {

/// Parse a task YAML. Throws InputError naming file, field and line.
TaskSpec load_task(const std::filesystem::path& yaml_file);

/// Same, from YAML text; `source` names the text in errors and
/// TaskSpec::source (and gives the default name, its stem). For tests and
/// fuzzing.
TaskSpec parse_task(const std::string& yaml_text, const std::filesystem::path& source);

}  // namespace hmpc
