// Files a run writes with `simulate --out DIR` (format in docs/output.md).
#pragma once
#include <string>

#include "sweep/scene_run.hpp"

namespace pipeflow {

/// timeseries.csv, density_s<k>.csv (one per species), texture.csv, initial.csv, scene.json,
/// summary.json in `dir` (created if missing).
void write_run_files(const std::string& dir, const Scene& scene, const RunOutcome& run);

}  // namespace pipeflow
