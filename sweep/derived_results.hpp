// Glue between stored runs and the analysis library: converts a run's scene, series and maps into
// analysis::RunInput and returns the derived scalars (docs/analysis.md). Used when a run finishes
// (scheduler) and by `pipeflow analyze`.
#pragma once
#include <map>
#include <string>
#include <vector>

#include "analysis/run_analysis.hpp"
#include "analysis/space_time.hpp"
#include "db/store.hpp"
#include "engine/scene.hpp"

namespace pipeflow {

analysis::DensityMap to_density_map(const db::SpaceTimeMap& m);
/// The species maps density_s0, density_s1, ... of a run, in species order.
std::vector<analysis::DensityMap> species_maps(const std::vector<db::SpaceTimeMap>& maps);

/// Texture rows a grain crosses falling one pipe length: helix starts * round(L / pitch), rings
/// round(L / spacing), none 0, random NaN (undefined).
double texture_turns(const Scene& s);

/// Derived scalars of a run from what the store holds. `scalars` supplies total_mass and
/// particles (recomputed from the scene when missing).
std::map<std::string, double> analyze_stored_run(const Scene& scene, const std::vector<db::SeriesColumn>& series,
                                                 const std::vector<db::SpaceTimeMap>& maps,
                                                 const std::map<std::string, double>& scalars,
                                                 const std::string& stop_reason);

}  // namespace pipeflow
