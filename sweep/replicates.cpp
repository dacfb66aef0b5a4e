#include "sweep/replicates.hpp"

#include <algorithm>
#include <cmath>

namespace pipeflow::replicates {

Stats stats_of(const std::vector<double>& values) {
  Stats s;
  s.n = values.size();
  if (s.n == 0) {
    s.error = s.error_rel = INFINITY;
    return s;
  }
  double sum = 0;
  for (double v : values) sum += v;
  s.mean = sum / static_cast<double>(s.n);
  if (s.n < 2) {
    s.error = s.error_rel = INFINITY;
    return s;
  }
  double ss = 0;
  for (double v : values) ss += (v - s.mean) * (v - s.mean);
  s.error = std::sqrt(ss / static_cast<double>(s.n - 1) / static_cast<double>(s.n));
  s.error_rel = s.error == 0 ? 0 : std::fabs(s.mean) > 0 ? s.error / std::fabs(s.mean) : INFINITY;
  return s;
}

bool target_met(const Stats& s, const Rule& rule) { return s.n >= rule.min && s.error_rel <= rule.stderr_rel; }

std::size_t seeds_wanted(std::size_t seeds, const std::vector<double>& values, const Rule& rule) {
  if (seeds < rule.min) return rule.min;
  const Stats s = stats_of(values);
  if (target_met(s, rule) || seeds >= rule.max) return seeds;
  std::size_t want = seeds + 1;
  if (s.n >= 2 && std::isfinite(s.error_rel)) {
    const double predicted = std::ceil(static_cast<double>(s.n) * (s.error_rel / rule.stderr_rel) *
                                       (s.error_rel / rule.stderr_rel) - 1e-9);
    // Seeds without the result (failed for good) count as run but not as values.
    if (predicted < 1e6) want = std::max(want, static_cast<std::size_t>(predicted) + (seeds - s.n));
    else want = rule.max;
  }
  return std::min(want, rule.max);
}

}  // namespace pipeflow::replicates
