#include "analysis/texture_frequency.hpp"

#include <cmath>
#include <limits>

#include "analysis/time_window.hpp"

namespace pipeflow::analysis {

double bulk_speed(double q, double mass, double length) {
  return mass > 0 ? q * length / mass : std::numeric_limits<double>::quiet_NaN();
}

double texture_frequency(double turns, double u, double length) { return turns * u / length; }

double onset_rate(const std::vector<double>& time, const std::vector<double>& c, double grains, double t_start) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (c.size() != time.size() || !(grains > 0)) return nan;
  std::size_t first = 0;
  while (first < time.size() && time[first] < t_start - kWindowStartSlack) ++first;
  if (time.size() < first + 2) return nan;
  const std::size_t last = time.size() - 1;
  const double span = time[last] - time[first];
  if (!(span > 0) || !std::isfinite(c[first]) || !std::isfinite(c[last])) return nan;
  return (c[last] - c[first]) / (grains * span);
}

}  // namespace pipeflow::analysis
