// Effective texture collision frequency (paper Sec. V): "the number of 2 pi spiral waves times the
// bulk falling velocity", per pipe length so that it is a frequency:
//   f = N_turns * u / L   [1/s],   u = q L / M   (bulk fall speed [m/s]; = q / (rho phi A) for one species)
// N_turns is the number of texture rows a grain crosses falling one pipe length: starts * L / pitch
// for a helix, L / spacing for rings, 0 without texture; undefined (NaN) for a random texture.
#pragma once

namespace pipeflow::analysis {

/// u = q L / M [m/s], positive downward.
double bulk_speed(double mass_flux, double mass, double length);
/// f = turns * u / L [1/s].
double texture_frequency(double turns, double bulk_speed, double length);

}  // namespace pipeflow::analysis
