#include "analysis/flux.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "analysis/time_window.hpp"

namespace pipeflow::analysis {

double linear_slope(const std::vector<double>& x, const std::vector<double>& y) {
  const std::size_t n = std::min(x.size(), y.size());
  if (n < 2) return 0;
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < n; ++i) mx += x[i], my += y[i];
  mx /= static_cast<double>(n);
  my /= static_cast<double>(n);
  double sxy = 0, sxx = 0;
  for (std::size_t i = 0; i < n; ++i) {
    sxy += (x[i] - mx) * (y[i] - my);
    sxx += (x[i] - mx) * (x[i] - mx);
  }
  return sxx > 0 ? sxy / sxx : 0;
}

FluxStats flux_stats(const std::vector<double>& time, const std::vector<double>& q, double t_start, int batches) {
  if (time.size() != q.size()) throw std::invalid_argument("flux_stats: time and q differ in length");
  std::vector<double> t, v;
  for (std::size_t i = 0; i < time.size(); ++i)
    if (in_window(time[i], t_start)) t.push_back(time[i]), v.push_back(q[i]);
  FluxStats s;
  s.samples = static_cast<int>(v.size());
  s.mean = batch_means(v, batches);
  s.slope = linear_slope(t, v);
  s.window = t.empty() ? 0 : t.back() - t.front();
  s.relative_change = s.mean.mean != 0 ? s.slope * s.window / std::fabs(s.mean.mean)
                                       : std::numeric_limits<double>::quiet_NaN();
  return s;
}

}  // namespace pipeflow::analysis
