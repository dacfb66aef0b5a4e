// Mean and standard error of a correlated time series by the method of batch means.
#pragma once
#include <vector>

namespace pipeflow {

struct MeanEstimate {
  double mean = 0;
  double stderr_ = 0;  ///< standard error of the mean [same unit as the data]
  int batches = 0;
  int samples = 0;
};

/// Splits `values` into `batches` contiguous batches of equal length (dropping the remainder at
/// the start) and returns the grand mean and sd(batch means)/sqrt(batches). With fewer than
/// 2 samples per batch the batch count is reduced; with < 2 batches stderr is 0.
MeanEstimate batch_means(const std::vector<double>& values, int batches = 10);

}  // namespace pipeflow
