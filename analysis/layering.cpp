#include "analysis/layering.hpp"

#include <cmath>
#include <limits>

#include "analysis/radial_segregation.hpp"

namespace pipeflow::analysis {

std::vector<double> mean_u_series(const DensityMap& radial, double pipe_radius, double reach, double length) {
  const double R2 = pipe_radius * pipe_radius, reach_w = reach * reach / R2;
  std::vector<double> u(static_cast<std::size_t>(radial.rows), std::numeric_limits<double>::quiet_NaN());
  for (int r = 0; r < radial.rows; ++r) {
    const RadialMoments m = radial_moments(radial, r, length, reach_w);
    if (m.count > 0) u[static_cast<std::size_t>(r)] = m.mean_w / reach_w;  // u = w R^2 / reach^2
  }
  return u;
}

Estimate layering_index(const Estimate& small, const Estimate& large) {
  return {small.value - large.value, std::hypot(small.stderr_, large.stderr_)};
}

Estimate excess_segregation(const Estimate& mixture, const Estimate& layering) {
  return {mixture.value - layering.value, std::hypot(mixture.stderr_, layering.stderr_)};
}

}  // namespace pipeflow::analysis
