#include "analysis/convergence.hpp"

#include <cmath>

namespace pipeflow::analysis {

double relative_error(double mean, double stderr_of_mean) {
  return std::isfinite(mean) && mean != 0 && std::isfinite(stderr_of_mean) ? stderr_of_mean / std::fabs(mean) : NAN;
}

bool flux_unsettled(std::optional<Regime> regime, double trend_relative) {
  return (regime && *regime == Regime::FreeFall) || (std::isfinite(trend_relative) && std::fabs(trend_relative) > kFluxTrendLimit);
}

}  // namespace pipeflow::analysis
