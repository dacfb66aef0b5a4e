// `pipeflow export`: a stored run as plain files (CSV and JSON) for other tools (docs/campaigns.md).
#pragma once
#include <map>
#include <string>
#include <vector>

#include "db/store.hpp"

namespace pipeflow {

/// Writes into `dir` (created if missing): timeseries.csv (one column per series, 17 digits),
/// <map name>.csv per space-time map (a row per time, a column per bin centre), scene.json (the
/// run's parameters) and results.json (its scalar results; NaN as null). Each file is written
/// whole or not at all (sweep/text_file.hpp); a failure throws std::runtime_error naming it.
void export_run(const std::string& dir, const std::string& params_json, const std::map<std::string, double>& scalars,
                const std::vector<db::SeriesColumn>& series, const std::vector<db::SpaceTimeMap>& maps);

}  // namespace pipeflow
