#include "analysis/texture_frequency.hpp"

#include <limits>

namespace pipeflow::analysis {

double bulk_speed(double q, double mass, double length) {
  return mass > 0 ? q * length / mass : std::numeric_limits<double>::quiet_NaN();
}

double texture_frequency(double turns, double u, double length) { return turns * u / length; }

}  // namespace pipeflow::analysis
