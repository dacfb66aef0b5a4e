// Replicates until the error bar is small (docs/campaigns.md "Replicates"): how many seeds a grid
// point needs, from what its seeds found so far. Pure: no scene, no store, no simulation.
#pragma once
#include <cstddef>
#include <vector>

namespace pipeflow::replicates {

struct Rule {
  double stderr_rel = 0.01;  ///< target: seed-to-seed standard error / |mean|
  std::size_t min = 2;       ///< seeds every point gets
  std::size_t max = 8;       ///< seeds no point goes beyond
};

/// Mean, seed-to-seed standard error (sample standard deviation / sqrt(n)) and their ratio
/// stderr / |mean| of a point's values (n < 2: stderr and ratio infinite; mean 0: ratio infinite
/// unless stderr is 0).
struct Stats {
  std::size_t n = 0;
  double mean = 0, error = 0, error_rel = 0;  ///< error: the standard error of the mean
};
Stats stats_of(const std::vector<double>& values);

/// Whether the values meet the target (at least `min` of them and stderr_rel <= target).
bool target_met(const Stats& s, const Rule& rule);

/// The seeds a point should have after this round, given `seeds` seeds already run (final) of
/// which `values` gave the result: `min` first; then, while the target is missed and fewer than
/// `max` seeds ran, the number the current error predicts (stderr falls as 1/sqrt(n):
/// ceil(n (stderr_rel / target)^2)), at least one more, at most `max`. Returns `seeds` when the
/// point is finished.
std::size_t seeds_wanted(std::size_t seeds, const std::vector<double>& values, const Rule& rule);

}  // namespace pipeflow::replicates
