// The mass flux over the averaging window: mean and standard error (batch means), and its trend.
#pragma once
#include <vector>

#include "analysis/batch_means.hpp"

namespace pipeflow::analysis {

struct FluxStats {
  MeanEstimate mean;            ///< <q> and its batch-means standard error [kg/s]
  double slope = 0;             ///< dq/dt of a least-squares line over the window [kg/s per s]
  double relative_change = 0;   ///< slope * window / |<q>| [-] (NaN if <q> = 0)
  double window = 0;            ///< length of the window [s]
  int samples = 0;
};

/// Least-squares slope of y(x) (0 for fewer than 2 points or no spread in x).
double linear_slope(const std::vector<double>& x, const std::vector<double>& y);

/// Statistics of q(t) over the samples with t >= t_start (the run's `time.transient`).
FluxStats flux_stats(const std::vector<double>& time, const std::vector<double>& q, double t_start,
                     int batches = 10);

}  // namespace pipeflow::analysis
