#include "analysis/batch_means.hpp"

#include <cmath>

namespace pipeflow {

MeanEstimate batch_means(const std::vector<double>& values, int batches) {
  MeanEstimate out;
  const int n = static_cast<int>(values.size());
  out.samples = n;
  if (n == 0) return out;
  while (batches > 1 && n / batches < 2) --batches;
  const int per = n / batches;
  const int skip = n - per * batches;  // drop the oldest remainder: they are closest to the transient
  std::vector<double> means(batches, 0.0);
  double total = 0;
  for (int b = 0; b < batches; ++b) {
    for (int k = 0; k < per; ++k) means[b] += values[skip + b * per + k];
    means[b] /= per;
    total += means[b];
  }
  out.mean = total / batches;
  out.batches = batches;
  if (batches >= 2) {
    double ss = 0;
    for (double m : means) ss += (m - out.mean) * (m - out.mean);
    out.stderr_ = std::sqrt(ss / (batches - 1) / batches);
  }
  return out;
}

}  // namespace pipeflow
