// Radial size segregation: do small grains gather at the wall or on the axis?
//
// Input: per-species radial profiles n_s(rho, t) [1/m^3] as recorded by the engine
// (engine/observers.hpp RadialMaps; stored as the maps radial_s<k>): column j covers
// rho^2 in [j, j + 1) * dz, dz = R^2 / cols [m^2] (bins of equal cross-section area), and holds the
// grain centres there / (pi dz L). Grains per bin: c_s(j) = n_s(j) pi dz L.
//
// Per grain, u = rho^2 / (R - r_s)^2 with r_s the grain's radius: rho^2 over the squared radius of
// the disc its centre can reach. A grain spread uniformly over that disc (the initial state,
// engine/init.cpp) has u uniform on [0, 1]: mean 1/2, variance 1/12, whatever its size, so the
// trivial excluded-area offset between species (large grains cannot come as close to the wall)
// is taken out.
//
// Radial segregation index (docs/analysis.md):
//   S_r = <u>_small - <u>_large   in (-1, 1)
//   0: mixed; > 0: the small grains nearer the wall than the large; < 0: the small grains nearer
//   the axis. (All small grains on the wall and all large ones on the axis: S_r -> 1.)
// Random-mixture floor: the species labels dealt at random over the grains of both species (their
// u values fixed): E[S_r] = 0 and Var[S_r] = sigma_u^2 N / (N - 1) (1/N_small + 1/N_large), sigma_u^2
// the pooled (population) variance of u, N = N_small + N_large. S_r is then close to normal
// (a difference of means of many grains), so E|S_r| = sqrt(2/pi) sqrt(Var[S_r]): that is the floor
// `radial_random` of |S_r|. For uniform discs sigma_u^2 = 1/12.
// From binned maps: u at the centre in rho^2 of the part of the bin the species can reach (the bin
// holding rho^2 = (R - r_s)^2 is cut there), and Sheppard's correction (+ width^2 / 12) for the
// variance within a bin; both exact for a density uniform within each bin.
#pragma once
#include <vector>

#include "analysis/space_time.hpp"

namespace pipeflow::analysis {

/// Count, mean and variance of w = rho^2 / R^2 of one species at one row of its radial map
/// (R^2 = cols * dz; length L [m] to turn densities into counts); reach_w = (R - r_s)^2 / R^2, the
/// largest w its centre reaches without overlapping the wall (>= 1: no bin is cut).
struct RadialMoments {
  double count = 0;
  double mean_w = 0;
  double var_w = 0;  ///< population variance, Sheppard-corrected (+ width^2 / 12 per bin)
};
RadialMoments radial_moments(const DensityMap& n, int row, double length, double reach_w = 1);

/// S_r and its floor from the two species' moments: reach_s = R - r_s [m], pipe radius R [m].
struct RadialSegregation {
  double index = 0;   ///< S_r
  double random = 0;  ///< sqrt(2/pi) sd[S_r] of a random mixture: the floor of |S_r|
};
RadialSegregation radial_segregation_of(const RadialMoments& small, double reach_small,
                                        const RadialMoments& large, double reach_large, double pipe_radius);

/// Geometry of the two species' maps.
struct RadialGeometry {
  double pipe_radius = 0;  ///< R [m]
  double length = 0;       ///< L [m]
  double reach_small = 0;  ///< R - r_small [m]
  double reach_large = 0;  ///< R - r_large [m]
};

struct RadialSeries {
  std::vector<double> time, index, random;  ///< one per row
  double index_mean = 0, random_mean = 0;   ///< over rows with t >= t_start (NaN if none)
};
RadialSeries radial_segregation_series(const DensityMap& small, const DensityMap& large,
                                       const RadialGeometry& g, double t_start);

}  // namespace pipeflow::analysis
