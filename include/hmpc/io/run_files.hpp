#pragma once
/// \file run_files.hpp
/// The files of a run: summary.json (the RunSummary as JSON) and log.csv
/// (the RunLog, one row per control step, columns as log_columns()).
#include <filesystem>
#include <string>

#include "hmpc/eval/run.hpp"

namespace hmpc {

/// The summary as JSON text.
std::string summary_json(const RunSummary& s, int indent = 2);

/// Write DIR/summary.json and DIR/log.csv (DIR is created).
void write_run(const RunResult& run, const std::filesystem::path& dir);

}  // namespace hmpc
