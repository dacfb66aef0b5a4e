// The per-point view of a campaign with replicates (`query --aggregate`, `plot phase`, `report`):
// the per-run table (db::Reader::campaign_table) folded over the seed axis, one row per point.
#pragma once
#include <string>

#include "db/store.hpp"
#include "sweep/replicates.hpp"

namespace pipeflow {

/// Columns the aggregate adds after the results (see aggregate_seeds).
inline constexpr const char* kSeedRuns = "seed_runs";
inline constexpr const char* kSeedCount = "seeds";
inline constexpr const char* kSeedTargetMet = "seed_target_met";

/// One row per point: the first seed's run_id, the grid values without `seed_axis`, a state
/// (done when some seed is done, else the first seed's), each result's mean over the done seeds
/// that have it (`regime`, a code: its most common value, ties to the lower code), then
/// seed_runs (seeds registered), seeds (seeds with `result`), <result>_seed_stderr and
/// <result>_seed_stderr_rel (replicates::stats_of) and seed_target_met (1 or 0, replicates::
/// target_met under `rule`). Points keep the order of their first seed.
db::Table aggregate_seeds(const db::Table& runs, const std::string& seed_axis, const std::string& result,
                          const replicates::Rule& rule);

}  // namespace pipeflow
