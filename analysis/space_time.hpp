// A space-time map n(z, t) as plain numbers: rows in time, columns along the periodic pipe axis z.
// The analysis library's own type (no database, no engine); sweep/ converts stored maps into it.
#pragma once
#include <cstddef>
#include <vector>

namespace pipeflow::analysis {

struct DensityMap {
  int rows = 0, cols = 0;  ///< rows = samples in time, cols = bins along z (periodic, cols * dz = L)
  double t0 = 0, dt = 0;   ///< time of row 0 and row spacing [s]
  double z0 = 0, dz = 0;   ///< centre of column 0 and bin width [m]
  std::vector<double> data;  ///< row-major, line number density [1/m]
  double at(int r, int c) const {
    return data[static_cast<std::size_t>(r) * static_cast<std::size_t>(cols) + static_cast<std::size_t>(c)];
  }
  double time(int r) const { return t0 + r * dt; }
  /// First row with time >= t (rows if none).
  int first_row_at(double t) const;
};

/// Element-wise sum of maps of the same shape (e.g. all species: the total density).
DensityMap sum_maps(const std::vector<DensityMap>& maps);

}  // namespace pipeflow::analysis
