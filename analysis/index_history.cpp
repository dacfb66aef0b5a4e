#include "analysis/index_history.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "analysis/time_window.hpp"

namespace pipeflow::analysis {

namespace {

/// Short batches of the whole series: mean time and mean value of each.
struct Batches {
  std::vector<double> time, value;
};

Batches short_batches(const std::vector<double>& t, const std::vector<double>& v) {
  constexpr int kShortBatches = 100;  // the build-up time's resolution: 1/100 of the run
  const int per = std::max(2, static_cast<int>(v.size()) / kShortBatches);
  Batches b;
  for (std::size_t i = 0; i + static_cast<std::size_t>(per) <= v.size(); i += static_cast<std::size_t>(per)) {
    double st = 0, sv = 0;
    for (int k = 0; k < per; ++k) st += t[i + static_cast<std::size_t>(k)], sv += v[i + static_cast<std::size_t>(k)];
    b.time.push_back(st / per);
    b.value.push_back(sv / per);
  }
  return b;
}

double build_up_time(const Batches& b, double level, double t_start) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (b.value.size() < 3) return nan;
  // Noise of one short batch: the spread of the short batches' means inside the window.
  double s = 0, ss = 0;
  int n = 0;
  for (std::size_t k = 0; k < b.value.size(); ++k)
    if (b.time[k] >= t_start) s += b.value[k], ss += b.value[k] * b.value[k], ++n;
  if (n < 2) return nan;
  const double mean = s / n, sd = std::sqrt(std::max(0.0, (ss - n * mean * mean) / (n - 1)));
  const double start = b.value.front(), rise = level - start;
  if (!(std::fabs(rise) > kGrowthSigmas * sd)) return nan;
  const double mark = start + (1 - std::exp(-1.0)) * rise;
  for (std::size_t k = 0; k < b.value.size(); ++k)
    if ((rise > 0 && b.value[k] >= mark) || (rise < 0 && b.value[k] <= mark)) return b.time[k];
  return nan;
}

}  // namespace

IndexHistory index_history(const std::vector<double>& time, const std::vector<double>& value, double t_start) {
  if (time.size() != value.size()) throw std::invalid_argument("index_history: time and values differ in length");
  std::vector<double> t, v, window;
  for (std::size_t i = 0; i < time.size(); ++i) {
    if (!std::isfinite(value[i])) continue;
    t.push_back(time[i]);
    v.push_back(value[i]);
    if (in_window(time[i], t_start)) window.push_back(value[i]);
  }
  IndexHistory h;
  h.window = batch_means(window);
  if (window.empty()) h.window.mean = h.window.stderr_ = std::numeric_limits<double>::quiet_NaN();
  h.window_trend = batch_trend(t, v, t_start);
  h.start_trend = batch_trend(t, v, t.empty() ? 0.0 : t.front());
  h.build_up_time = build_up_time(short_batches(t, v), h.window.mean, t_start - kWindowStartSlack);
  return h;
}

bool grows(const Trend& t) {
  return std::isfinite(t.slope) && std::isfinite(t.stderr_) && t.stderr_ > 0 && t.slope > kGrowthSigmas * t.stderr_;
}

}  // namespace pipeflow::analysis
