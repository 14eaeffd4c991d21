#pragma once
/// \file case_file.hpp
/// Case files (YAML, docs/tuning.md, "Cases from the benchmark"): the
/// training and held-out cases of a tuning, each a robot file, a task file
/// and the speed the task runs at. `python/tune_cases.py` writes one from a
/// benchmark's summary.json (its splits at their edge speeds).
///
///     training:
///       - {robot: ../robots/D.yaml, task: ../tasks/spiral.yaml, speed: 4}
///     heldout:
///       - {robot: ../robots/panda.yaml, task: ../tasks/zigzag.yaml, speed: 1.414}
#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "hmpc/task/trajectory.hpp"

namespace hmpc {

struct CaseFileLimits {
  static constexpr std::size_t max_bytes = std::size_t{1} << 20;
  static constexpr std::size_t max_cases = 10000;  ///< over both lists
};

/// One case: files as written in the case file, resolved against the case
/// file's folder when relative; speed in (0, kMaxTaskSpeed] (TaskSpec time
/// scaling, 1 = as written).
struct CaseEntry {
  std::filesystem::path robot, task;
  double speed = 1.0;
  std::string field;  ///< where it is in the file: "training[3]", for messages
  int line = -1;      ///< its 1-based line in the file (-1: unknown)
};

struct CaseList {
  std::vector<CaseEntry> training;  ///< at least one
  std::vector<CaseEntry> heldout;   ///< may be empty
};

/// Parse a case file. Throws InputError naming the file, the field
/// ("training[3].speed") and the line: also for a file that is not a
/// regular file, is over CaseFileLimits::max_bytes, holds more than one YAML
/// document, an unknown key, no training case, more than max_cases, or a
/// case (robot, task, speed) listed twice, in either list. An empty or
/// absent `heldout` is no held-out case. The robot and task files
/// themselves are not read here.
CaseList load_case_list(const std::filesystem::path& yaml_file);

/// Same, from YAML text; relative paths resolve against `source`'s folder.
CaseList parse_case_list(const std::string& yaml_text, const std::filesystem::path& source);

}  // namespace hmpc
