// Synthetic radial maps for the tests of the radial analyses (S_r, the layering control, the core
// share): rows of n_s(rho, t) binned as the engine records them (engine/observers.hpp RadialMaps:
// `bins` bins of equal area in w = rho^2 / R^2, each grain adding 1 / (pi (R^2 / bins) L) [1/m^3] to
// its bin), from the grains' w values.
#pragma once
#include <algorithm>
#include <numbers>
#include <vector>

#include "analysis/space_time.hpp"

namespace pipeflow::analysis::synthetic {

/// Appends one row to m (its shape set by the first row: `bins` bins of R^2 / bins [m^2], rows 0.01 s apart).
inline void add_radial_row(DensityMap& m, const std::vector<double>& w, double R, double L, int bins) {
  const double dz = R * R / bins;
  if (m.cols == 0) m.cols = bins, m.dz = dz, m.z0 = 0.5 * dz, m.dt = 0.01;
  std::vector<double> row(static_cast<std::size_t>(bins), 0.0);
  for (double x : w)
    row[static_cast<std::size_t>(std::clamp(static_cast<int>(x * bins), 0, bins - 1))] += 1 / (std::numbers::pi * dz * L);
  m.data.insert(m.data.end(), row.begin(), row.end());
  ++m.rows;
}

/// n values spread evenly over [lo, hi] (a deterministic uniform density in area when they are w).
inline std::vector<double> evenly(int n, double lo, double hi) {
  std::vector<double> w;
  for (int i = 0; i < n; ++i) w.push_back(lo + (hi - lo) * (i + 0.5) / n);
  return w;
}

}  // namespace pipeflow::analysis::synthetic
