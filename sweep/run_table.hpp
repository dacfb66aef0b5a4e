// The per-run table of a campaign as `query` prints it and the Python module's Results.runs()
// returns it: one row per run, grid values, state, scalar results, and the regime's name.
#pragma once
#include <string>

#include "db/reader.hpp"

namespace pipeflow {

/// `t` with a text column `regime_name` right after a numeric `regime` column (docs/analysis.md);
/// unchanged without one.
db::Table with_regime_names(db::Table t);

/// Reader::campaign_table with the regime's names: what `query --db F --campaign C` prints.
db::Table campaign_run_table(const db::Reader& store, const std::string& campaign);

}  // namespace pipeflow
