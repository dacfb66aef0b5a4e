// "Segregation that grows", as numbers (docs/analysis.md): for an index series X(t) with a
// random-mixture floor F(t),
//   - last third over floor: mean of X over the last third of the window's rows / mean of F over
//     the same rows (about 1 for a random mixture, > 1 for segregation);
//   - trend: the least-squares slope of X(t) over the window with its standard error by batch
//     means: the window's rows are cut into B contiguous batches of equal length (B = 10, the
//     remainder dropped at the start, as analysis/batch_means), a straight line is fitted through
//     the B points (batch mean time, batch mean X), and its slope's error is the ordinary one of
//     that fit, sqrt(sum of squared residuals / (B - 2) / sum (t_b - <t>)^2). Batches much longer
//     than the correlation time of X are nearly independent, so the error holds for correlated
//     series where the naive per-sample error would be far too small.
#pragma once
#include <vector>

namespace pipeflow::analysis {

struct Trend {
  double slope = 0;    ///< [unit of X per s]
  double stderr_ = 0;  ///< standard error of the slope (NaN with fewer than 3 batches)
  int batches = 0;
  int samples = 0;
};

/// Slope of y(t) over the samples with t >= t_start (non-finite y skipped), batch-means error.
Trend batch_trend(const std::vector<double>& time, const std::vector<double>& y, double t_start,
                  int batches = 10);

/// Mean of value / mean of floor over the last third of the rows with t >= t_start (rows with a
/// non-finite value or floor skipped; NaN if none or the floor's mean is not > 0).
double last_third_over_floor(const std::vector<double>& time, const std::vector<double>& value,
                             const std::vector<double>& floor, double t_start);

}  // namespace pipeflow::analysis
