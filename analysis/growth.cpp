#include "analysis/growth.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "analysis/time_window.hpp"

namespace pipeflow::analysis {

Trend batch_trend(const std::vector<double>& time, const std::vector<double>& y, double t_start, int batches) {
  if (time.size() != y.size()) throw std::invalid_argument("batch_trend: time and values differ in length");
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> t, v;
  for (std::size_t i = 0; i < time.size(); ++i)
    if (in_window(time[i], t_start) && std::isfinite(y[i])) t.push_back(time[i]), v.push_back(y[i]);
  Trend out;
  const int n = static_cast<int>(v.size());
  out.samples = n;
  if (n < 2) return {nan, nan, 0, n};
  // Batches as analysis/batch_means: at least 2 samples each, the remainder dropped at the start.
  while (batches > 1 && n / batches < 2) --batches;
  const int per = n / batches, skip = n - per * batches;
  std::vector<double> tb(static_cast<std::size_t>(batches), 0.0), yb(static_cast<std::size_t>(batches), 0.0);
  for (int b = 0; b < batches; ++b) {
    for (int k = 0; k < per; ++k) {
      tb[static_cast<std::size_t>(b)] += t[static_cast<std::size_t>(skip + b * per + k)];
      yb[static_cast<std::size_t>(b)] += v[static_cast<std::size_t>(skip + b * per + k)];
    }
    tb[static_cast<std::size_t>(b)] /= per;
    yb[static_cast<std::size_t>(b)] /= per;
  }
  out.batches = batches;
  if (batches < 2) return {nan, nan, batches, n};
  double mt = 0, my = 0;
  for (int b = 0; b < batches; ++b) mt += tb[static_cast<std::size_t>(b)], my += yb[static_cast<std::size_t>(b)];
  mt /= batches;
  my /= batches;
  double sxx = 0, sxy = 0;
  for (int b = 0; b < batches; ++b) {
    const double dt = tb[static_cast<std::size_t>(b)] - mt;
    sxx += dt * dt;
    sxy += dt * (yb[static_cast<std::size_t>(b)] - my);
  }
  if (!(sxx > 0)) return {nan, nan, batches, n};
  out.slope = sxy / sxx;
  if (batches < 3) {
    out.stderr_ = nan;
    return out;
  }
  double ss = 0;
  for (int b = 0; b < batches; ++b) {
    const double r = yb[static_cast<std::size_t>(b)] - my - out.slope * (tb[static_cast<std::size_t>(b)] - mt);
    ss += r * r;
  }
  out.stderr_ = std::sqrt(ss / (batches - 2) / sxx);
  return out;
}

double last_third_over_floor(const std::vector<double>& time, const std::vector<double>& value,
                             const std::vector<double>& floor, double t_start) {
  if (time.size() != value.size() || time.size() != floor.size())
    throw std::invalid_argument("last_third_over_floor: series differ in length");
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::size_t first = 0;
  while (first < time.size() && time[first] < t_start - kWindowStartSlack) ++first;
  const std::size_t window = time.size() - first;
  if (window == 0) return nan;
  const std::size_t from = first + window - (window + 2) / 3;  // the last ceil(window / 3) rows
  double sv = 0, sf = 0;
  int n = 0;
  for (std::size_t i = from; i < time.size(); ++i)
    if (std::isfinite(value[i]) && std::isfinite(floor[i])) sv += value[i], sf += floor[i], ++n;
  if (n == 0 || !(sf > 0)) return nan;
  return sv / sf;
}

}  // namespace pipeflow::analysis
