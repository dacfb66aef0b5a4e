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
/// The maps <prefix>0, <prefix>1, ... of a run, in species order (stops at the first missing one):
/// "density_s" for n_s(z, t), "radial_s" for n_s(rho, t) (docs/schema.md).
std::vector<analysis::DensityMap> numbered_maps(const std::vector<db::SpaceTimeMap>& maps, const std::string& prefix);

/// Texture rows a grain crosses falling one pipe length: helix starts * round(L / pitch), rings
/// round(L / spacing), none 0, random NaN (undefined).
double texture_turns(const Scene& s);

/// Derived scalars of a run from what the store holds. `scalars` supplies total_mass and
/// particles (recomputed from the scene when missing). Runs stored before the radial maps
/// (radial_s<k>) and the onset series (onsets_<kind>_s<k>) were recorded get NaN for the
/// radial index and the collision rates.
std::map<std::string, double> analyze_stored_run(const Scene& scene, const std::vector<db::SeriesColumn>& series,
                                                 const std::vector<db::SpaceTimeMap>& maps,
                                                 const std::map<std::string, double>& scalars,
                                                 const std::string& stop_reason);

}  // namespace pipeflow
