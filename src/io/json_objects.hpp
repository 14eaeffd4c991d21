#pragma once
// The run's JSON objects as nlohmann::json, for the files that nest them
// (results.cpp's compare, sweep and long-run summaries), so that a run
// summary goes into a larger document as an object and not through its
// text. Private to io: nlohmann stays out of the public headers.
#include <nlohmann/json.hpp>

#include "hmpc/eval/run.hpp"

namespace hmpc::detail {

/// summary.json's object: summary_json(s) is summary_object(s).dump(indent).
nlohmann::json summary_object(const RunSummary& s);
/// The plant's disturbances as summary.json's "disturbances" records them.
nlohmann::json disturbances_object(const PlantOptions& d, bool controller_informed);

}  // namespace hmpc::detail
