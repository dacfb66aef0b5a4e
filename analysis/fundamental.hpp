// The fundamental diagram q(phi) of one line of a campaign grid (e.g. one aspect ratio) and the
// kinematic-wave prediction (paper Sec. III, eq. 7): density waves travel at c = dq/dN, forward
// (with the flow) where q rises with the density and backward where it falls.
// With q in kg/s and the line mass density lambda = M / L [kg/m] (proportional to phi and N):
//   c_kin = dq/dlambda [m/s], positive = with the flow (downward), directly comparable to the
//   measured wave speed (analysis/wave_speed.hpp uses the same sign convention).
#pragma once
#include <vector>

namespace pipeflow::analysis {

/// dy/dx at every x (x strictly increasing): second-order central differences on a non-uniform
/// grid inside, one-sided first-order differences at the two ends; exact for a straight line.
/// Fewer than two points: NaN.
std::vector<double> finite_difference(const std::vector<double>& x, const std::vector<double>& y);

struct FundamentalPoint {
  double phi = 0;        ///< volume fraction [-]
  double q = 0;          ///< mean mass flux [kg/s]
  double lambda = 0;     ///< line mass density M / L [kg/m]
};

struct FundamentalRow {
  double phi = 0, q = 0, lambda = 0;
  double dq_dphi = 0;    ///< [kg/s]
  double c_kin = 0;      ///< dq/dlambda [m/s], + = with the flow
  int direction = 0;     ///< sign of dq/dphi: +1 forward (with the flow), -1 backward, 0 flat/NaN
};

/// Sorts the points by phi and differentiates.
std::vector<FundamentalRow> fundamental_diagram(std::vector<FundamentalPoint> points);

}  // namespace pipeflow::analysis
