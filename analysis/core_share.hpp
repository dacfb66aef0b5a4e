// The core share: radial segregation where no wall layer reaches (docs/analysis.md, "Core share").
//
// The core is the disc rho < R_c = R - 2 d_large (R the pipe radius, d_large the largest grain's
// diameter): two large-grain layers away from the wall, so neither species' wall layering
// (analysis/layering.hpp) reaches it. Its small-grain share of the solids is
//   c = v_s n_s / (v_s n_s + v_l n_l),   v = d^3 (grain volume up to pi/6), n the grains in the core,
// counted from the radial maps n_s(rho) (bins of equal area; a bin cut by R_c counts in proportion
// to its area inside, exact for a density uniform within the bin).
// Random floor: a species spread uniformly over the disc its centre reaches (radius R - r_s, the
// initial state of engine/init.cpp) has a fraction f_s = R_c^2 / (R - r_s)^2 of its N_s grains in
// the core, so
//   c_random = v_s N_s f_s / (v_s N_s f_s + v_l N_l f_l);
// c < c_random: small grains have left the core (towards the wall), c > c_random: they gather in it.
// Finite numbers: n grains in the core, labelled small with probability p = N_s f_s / (N_s f_s +
// N_l f_l), give the number share x a standard deviation sqrt(p (1 - p) / n), and c its image
//   noise = v_s v_l / (v_s p + v_l (1 - p))^2 sqrt(p (1 - p) / n)   (first order in x - p),
// the spread of one snapshot's c in a random mixture.
#pragma once
#include "analysis/space_time.hpp"

namespace pipeflow::analysis {

struct CoreGeometry {
  double pipe_radius = 0;    ///< R [m]
  double length = 0;         ///< L [m]
  double d_small = 0;        ///< [m]
  double d_large = 0;        ///< [m]; the core is rho < R - 2 d_large
};

struct CoreShare {
  double share = 0;   ///< c (NaN without grains in the core)
  double random = 0;  ///< c_random
  double noise = 0;   ///< sd of one snapshot's c in a random mixture
};

/// One row of the two species' radial maps (same shape).
CoreShare core_share_at(const DensityMap& small, const DensityMap& large, int row, const CoreGeometry& g);

}  // namespace pipeflow::analysis
