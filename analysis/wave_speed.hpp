// Speed of density waves from a space-time density map n(z, t), periodic in z.
//
// Kinematic waves (paper Sec. III, eqs. 6-8): N(z, t) = F(z - c t), so a profile at t + tau is the
// profile at t shifted by c tau. We cross-correlate mean-removed profiles tau apart over every
// periodic shift s (in bins), sum the correlation over all pairs of the window, take its peak with
// sub-bin parabolic interpolation and divide the shift by tau.
//
// Sign convention: the engine's z axis points up and the grains fall (-z). `speed_z` is the lab-
// frame speed along +z; `speed` = -speed_z is positive for waves travelling WITH the flow
// (downward, "forward" in the paper) and negative for waves travelling against it (upward,
// "backward"), the same sign convention as the mass flux q (positive downward).
#pragma once
#include "analysis/space_time.hpp"

namespace pipeflow::analysis {

struct WaveSpeed {
  bool valid = false;      ///< false: too few rows, an empty map, or no fluctuation at all
  double speed_z = 0;      ///< lab-frame pattern speed along +z [m/s]
  double speed = 0;        ///< = -speed_z: positive along the flow (downward) [m/s]
  double coherence = 0;    ///< normalised cross-correlation at the peak, in [-1, 1]: 1 = the
                           ///< pattern moves rigidly, ~0 = no travelling pattern
  double amplitude = 0;    ///< rms of n(z) about its row mean / mean n [-], averaged over rows
  double noise_ratio = 0;  ///< measured variance of n(z) / Poisson variance mean(n)/dz [-];
                           ///< ~1 for independent grains, >> 1 for clusters and plugs
  int lag_rows = 0;        ///< time lag used, in rows (tau = lag_rows * dt)
  int pairs = 0;           ///< profile pairs that entered the correlation
};

/// Measures the wave speed over the rows with t >= t_start. The lag is chosen so that the pattern
/// moves about 8 bins (at most a quarter of the pipe) between the two profiles of a pair: first
/// estimated at a lag of one row, then refined.
WaveSpeed wave_speed(const DensityMap& n, double t_start = 0);

/// The same at a fixed lag (in rows); exposed for tests.
WaveSpeed wave_speed_at_lag(const DensityMap& n, int first_row, int lag_rows);

}  // namespace pipeflow::analysis
