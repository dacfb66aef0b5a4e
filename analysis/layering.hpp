// The wall-layering control of the radial index (docs/analysis.md, "Layering control").
//
// Grains pack in layers against a wall, at a distance set by their own radius, so a binary mixture
// shows S_r = <u>_small - <u>_large != 0 (analysis/radial_segregation.hpp) even where nothing
// separates the species: each species only sits where its own contact layers are. The control
// runs each species alone in the same pipe (same D, L, wall and texture) at the partial volume
// fraction it has in the mixture, phi_s = phi v_s (v_s its volume share: the same number of
// grains). Its radial profile n_s(rho) is then the profile the species would have in the mixture
// from layering alone, and combining the two single-species profiles gives the index of that
// mixture:
//   S_r,layer = <u>_small,alone - <u>_large,alone,   u = rho^2 / (R - r_s)^2,
// the very S_r of a mixture whose two species have those two profiles, because S_r is a
// difference of per-species means. The excess segregation of the mixture is
//   E_r = S_r - S_r,layer,   se(E_r) = sqrt(se(S_r)^2 + se(<u>_small,alone)^2 + se(<u>_large,alone)^2)
// (independent runs: errors add in quadrature), each standard error by batch means over the
// window.
#pragma once
#include <vector>

#include "analysis/batch_means.hpp"
#include "analysis/space_time.hpp"

namespace pipeflow::analysis {

/// <u> of one species at every row of its radial map, u = rho^2 / reach^2 with reach = R - r_s [m]
/// (pipe radius R [m], length L [m]); NaN at rows without grains.
std::vector<double> mean_u_series(const DensityMap& radial, double pipe_radius, double reach, double length);

/// A value and its standard error.
struct Estimate {
  double value = 0;
  double stderr_ = 0;
};

/// S_r of a mixture from its species' <u> measured alone (each a window mean with its error).
Estimate layering_index(const Estimate& u_small_alone, const Estimate& u_large_alone);

/// E_r = S_r - S_r,layer with the errors in quadrature.
Estimate excess_segregation(const Estimate& mixture_index, const Estimate& layering);

}  // namespace pipeflow::analysis
