// Every per-run derived result in one call, as named scalars (stored in the results table by the
// scheduler when a run finishes, and recomputed by `pipeflow analyze`). Definitions: docs/analysis.md.
#pragma once
#include <map>
#include <string>
#include <vector>

#include "analysis/regime.hpp"
#include "analysis/space_time.hpp"

namespace pipeflow::analysis {

/// Cumulative contact onsets of one species' grains at each sample (engine ContactOnsets).
struct OnsetSeries {
  std::vector<double> grain, wall, texture;
};

struct RunInput {
  std::vector<double> time;              ///< sample times [s]
  std::vector<double> mass_flux;         ///< q(t) [kg/s], positive downward
  std::vector<double> texture_contacts;  ///< grain-texture contacts at each sample (may be empty)
  std::vector<DensityMap> species_maps;  ///< n_s(z, t) [1/m] per species (may be empty)
  /// n_s(rho, t) [1/m^3] per species, columns over rho^2 (analysis/radial_segregation.hpp); may
  /// be empty (runs stored before radial profiles were recorded)
  std::vector<DensityMap> radial_maps;
  std::vector<OnsetSeries> onsets;          ///< per species, one value per sample (may be empty)
  std::vector<double> species_diameters;    ///< d_s [m] (may be empty: sizes unknown)
  std::vector<double> species_grains;       ///< N_s (may be empty)
  double t_start = 0;        ///< start of the averaging window (time.transient) [s]
  double mass = 0;           ///< total grain mass M [kg]
  double length = 1;         ///< pipe length L [m]
  double pipe_diameter = 0;  ///< D [m]
  double gravity = 9.81;     ///< [m/s^2]
  double particles = 0;      ///< number of grains
  double texture_turns = 0;  ///< texture rows crossed per pipe length (NaN: undefined)
  bool stopped_jammed = false;
};

/// Names of the scalars analyze_run returns for every run (always all of them; NaN where undefined).
const std::vector<std::string>& run_scalar_names();
/// run_scalar_names() plus the per-species names for a run of `species` species
/// (collision_rate_grain_s<k>, collision_rate_wall_s<k>, collision_rate_texture_s<k>).
std::vector<std::string> run_scalar_names(std::size_t species);

std::map<std::string, double> analyze_run(const RunInput& in, const RegimeThresholds& t = {});

}  // namespace pipeflow::analysis
