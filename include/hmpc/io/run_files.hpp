#pragma once
/// \file run_files.hpp
/// The files of a run: summary.json (the RunSummary as JSON) and log.csv
/// (the RunLog, one row per control step, columns as log_columns()).
/// summary.json is the marker of a complete run: written last, and removed
/// before a new log.csv replaces an old one.
#include <filesystem>
#include <string>

#include "hmpc/eval/run.hpp"
#include "hmpc/io/output.hpp"

namespace hmpc {

/// The summary as JSON text.
std::string summary_json(const RunSummary& s, int indent = 2);
/// The `disturbances` object of summary.json (delay, noise, model error,
/// payload, seed, controller_informed), as compact JSON.
std::string disturbances_json(const PlantOptions& d, bool controller_informed);

/// The log as CSV: a header of column names, one row per step, "%.9g".
/// Written with an AtomicFile (WriteError, Interrupted).
void write_log_csv(const RunLog& log, const std::filesystem::path& file,
                   const StopFlag* stop = nullptr);

/// Into DIR (created): remove DIR/summary.json, write DIR/log.csv, then
/// DIR/summary.json, each atomically. Interrupted or failed half-way, DIR
/// holds no summary.json. Throws WriteError, Interrupted.
void write_run(const RunResult& run, const std::filesystem::path& dir,
               const StopFlag* stop = nullptr);

}  // namespace hmpc
