// Effective texture collision frequency (paper Sec. V): "the number of 2 pi spiral waves times the
// bulk falling velocity", per pipe length so that it is a frequency:
//   f = N_turns * u / L   [1/s],   u = q L / M   (bulk fall speed [m/s]; = q / (rho phi A) for one species)
// N_turns is the number of texture rows a grain crosses falling one pipe length: starts * L / pitch
// for a helix, L / spacing for rings, 0 without texture; undefined (NaN) for a random texture.
//
// Measured beside it (docs/analysis.md "Collision rates"): contact onsets per grain per second
// from the engine's cumulative onset counts C(t) at the samples (engine/engine.hpp ContactOnsets),
//   rate = (C(t_last) - C(t_first)) / (N_s (t_last - t_first))   [1/s per grain]
// over the samples with t >= t_start, N_s the grains of the species.
#pragma once
#include <vector>

namespace pipeflow::analysis {

/// u = q L / M [m/s], positive downward.
double bulk_speed(double mass_flux, double mass, double length);
/// f = turns * u / L [1/s].
double texture_frequency(double turns, double bulk_speed, double length);

/// Contact onsets per grain per second over the window t >= t_start from cumulative counts at
/// the samples (NaN with fewer than two samples in the window, no grains or no counts).
double onset_rate(const std::vector<double>& time, const std::vector<double>& cumulative, double grains,
                  double t_start);

}  // namespace pipeflow::analysis
