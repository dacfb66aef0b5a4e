#include "analysis/space_time.hpp"

#include <stdexcept>

namespace pipeflow::analysis {

int DensityMap::first_row_at(double t) const {
  for (int r = 0; r < rows; ++r)
    if (time(r) >= t - 1e-9 * (dt > 0 ? dt : 1)) return r;
  return rows;
}

DensityMap sum_maps(const std::vector<DensityMap>& maps) {
  if (maps.empty()) return {};
  DensityMap out = maps.front();
  for (std::size_t k = 1; k < maps.size(); ++k) {
    if (maps[k].rows != out.rows || maps[k].cols != out.cols)
      throw std::invalid_argument("sum_maps: maps of different shapes");
    for (std::size_t i = 0; i < out.data.size(); ++i) out.data[i] += maps[k].data[i];
  }
  return out;
}

}  // namespace pipeflow::analysis
