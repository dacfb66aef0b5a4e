#include "analysis/wave_speed.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace pipeflow::analysis {

namespace {

/// Mean-removed profile of row r and its sum of squares.
std::vector<double> anomaly(const DensityMap& n, int r, double& ss, double& mean) {
  std::vector<double> a(static_cast<std::size_t>(n.cols));
  mean = 0;
  for (int j = 0; j < n.cols; ++j) mean += n.at(r, j);
  mean /= n.cols;
  ss = 0;
  for (int j = 0; j < n.cols; ++j) {
    a[static_cast<std::size_t>(j)] = n.at(r, j) - mean;
    ss += a[static_cast<std::size_t>(j)] * a[static_cast<std::size_t>(j)];
  }
  return a;
}

}  // namespace

WaveSpeed wave_speed_at_lag(const DensityMap& n, int first_row, int lag) {
  WaveSpeed w;
  w.lag_rows = lag;
  const int cols = n.cols;
  if (cols < 4 || lag < 1 || first_row + lag >= n.rows || !(n.dt > 0) || !(n.dz > 0)) return w;
  std::vector<std::vector<double>> a(static_cast<std::size_t>(n.rows));
  std::vector<double> ss(static_cast<std::size_t>(n.rows)), mean(static_cast<std::size_t>(n.rows));
  double var_sum = 0, poisson_sum = 0, amp_sum = 0;
  int amp_rows = 0;
  for (int r = first_row; r < n.rows; ++r) {
    auto k = static_cast<std::size_t>(r);
    a[k] = anomaly(n, r, ss[k], mean[k]);
    var_sum += ss[k] / cols;
    poisson_sum += mean[k] / n.dz;  // counts are Poisson: var(count) = count, n = count / dz
    if (mean[k] > 0) amp_sum += std::sqrt(ss[k] / cols) / mean[k], ++amp_rows;
  }
  w.amplitude = amp_rows ? amp_sum / amp_rows : 0;
  w.noise_ratio = poisson_sum > 0 ? var_sum / poisson_sum : 0;
  // C(s) = sum_pairs sum_j a_r(j) a_{r+lag}(j + s) / sum_pairs sqrt(ss_r ss_{r+lag})
  std::vector<double> c(static_cast<std::size_t>(cols), 0.0);
  double norm = 0;
  for (int r = first_row; r + lag < n.rows; ++r) {
    const auto& p = a[static_cast<std::size_t>(r)];
    const auto& q = a[static_cast<std::size_t>(r + lag)];
    const double d = std::sqrt(ss[static_cast<std::size_t>(r)] * ss[static_cast<std::size_t>(r + lag)]);
    if (!(d > 0)) continue;
    norm += d;
    ++w.pairs;
    for (int s = 0; s < cols; ++s) {
      double sum = 0;
      for (int j = 0, k = s; j < cols; ++j, k = (k + 1 == cols ? 0 : k + 1))
        sum += p[static_cast<std::size_t>(j)] * q[static_cast<std::size_t>(k)];
      c[static_cast<std::size_t>(s)] += sum;
    }
  }
  if (!(norm > 0)) return w;
  for (double& x : c) x /= norm;
  const int best = static_cast<int>(std::max_element(c.begin(), c.end()) - c.begin());
  auto at = [&](int s) { return c[static_cast<std::size_t>(((s % cols) + cols) % cols)]; };
  const double ym = at(best - 1), y0 = at(best), yp = at(best + 1);
  const double den = ym - 2 * y0 + yp;
  const double delta = den < 0 ? std::clamp(0.5 * (ym - yp) / den, -0.5, 0.5) : 0.0;
  double shift = best + delta;            // in bins, in [0, cols)
  if (shift > 0.5 * cols) shift -= cols;  // to (-cols/2, cols/2]
  w.coherence = y0;
  w.speed_z = shift * n.dz / (lag * n.dt);
  w.speed = -w.speed_z;
  w.valid = true;
  return w;
}

WaveSpeed wave_speed(const DensityMap& n, double t_start) {
  const int first = n.first_row_at(t_start);
  const int rows = n.rows - first;
  WaveSpeed w = wave_speed_at_lag(n, first, 1);
  if (!w.valid) return w;
  // Shift per row in bins; aim for ~8 bins (at most cols/4) per pair, at most half the window: a
  // shift of many bins measures the speed to a fraction of a bin, yet stays short of the
  // periodic wrap at cols/2.
  constexpr double kTargetShiftBins = 8.0, kMaxShiftShareOfCols = 0.25;
  const double per_row = std::fabs(w.speed_z) * n.dt / n.dz;
  const double target = std::min(kTargetShiftBins, kMaxShiftShareOfCols * n.cols);
  const int max_lag = std::max(1, rows / 2);
  const int lag = per_row > 0 ? std::clamp(static_cast<int>(std::lround(target / per_row)), 1, max_lag) : max_lag;
  if (lag == 1) return w;
  WaveSpeed refined = wave_speed_at_lag(n, first, lag);
  // A pattern that lives shorter than the lag decorrelates; keep the lag-1 answer then (when the
  // longer lag keeps less than half of the lag-1 coherence).
  constexpr double kCoherenceKept = 0.5;
  return refined.valid && refined.coherence >= kCoherenceKept * w.coherence ? refined : w;
}

}  // namespace pipeflow::analysis
