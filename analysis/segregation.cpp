#include "analysis/segregation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace pipeflow::analysis {

Segregation segregation_of_counts(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) throw std::invalid_argument("segregation: count vectors differ in length");
  const double nan = std::numeric_limits<double>::quiet_NaN();
  double na = 0, nb = 0;
  for (std::size_t k = 0; k < a.size(); ++k) na += a[k], nb += b[k];
  if (!(na > 0) || !(nb > 0)) return {nan, nan, nan, nan, nan};
  Segregation s;
  const double P = na / (na + nb);
  double weighted = 0, total = 0;
  int occupied = 0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    s.vfd += 0.5 * std::fabs(a[k] / na - b[k] / nb);
    const double p = (a[k] + b[k]) / (na + nb);
    s.vfd_random += 0.5 * std::sqrt(2 / std::numbers::pi * p * (1 - p) * (1 / na + 1 / nb));
    const double n = a[k] + b[k];
    if (n > 0) {
      const double x = a[k] / n;
      weighted += n * (x - P) * (x - P);
      total += n;
      ++occupied;
    }
  }
  const double s2 = weighted / total, s0 = P * (1 - P), sr = s0 / (total / occupied);
  s.lacey = s0 > sr ? (s0 - s2) / (s0 - sr) : nan;
  s.lacey_variance = s2;
  // Random labels on fixed cell totals: E[s^2] = P (1 - P) (C - 1) / (N - 1) (header).
  s.lacey_variance_random = total > 1 ? s0 * (occupied - 1) / (total - 1) : nan;
  return s;
}

SpeciesPair size_extremes(const std::vector<double>& d, int species) {
  SpeciesPair p;
  if (species < 2) return p;
  p.valid = true;
  p.small = 0;
  p.large = species - 1;
  if (static_cast<int>(d.size()) != species) return p;
  double lo = d[0], hi = d[0];
  for (int s = 0; s < species; ++s) lo = std::min(lo, d[static_cast<std::size_t>(s)]), hi = std::max(hi, d[static_cast<std::size_t>(s)]);
  if (lo == hi) return p;
  for (int s = species - 1; s >= 0; --s)
    if (d[static_cast<std::size_t>(s)] == lo) p.small = s;
  for (int s = 0; s < species; ++s)
    if (d[static_cast<std::size_t>(s)] == hi) p.large = s;
  return p;
}

std::vector<double> cell_counts(const DensityMap& n, int row, int cells) {
  std::vector<double> c(static_cast<std::size_t>(cells), 0.0);
  for (int j = 0; j < n.cols; ++j)
    c[static_cast<std::size_t>(static_cast<long long>(j) * cells / n.cols)] += n.at(row, j) * n.dz;
  return c;
}

SegregationSeries segregation_series(const DensityMap& a, const DensityMap& b, double cell_width, double t_start) {
  if (a.rows != b.rows || a.cols != b.cols)
    throw std::invalid_argument("segregation: the species maps differ in shape");
  SegregationSeries out;
  if (a.cols == 0) return out;
  const double length = a.cols * a.dz;
  out.cells = std::clamp(static_cast<int>(std::floor(length / std::max(cell_width, a.dz))), 1, a.cols);
  out.cell_width = length / out.cells;
  double sv = 0, sr = 0, sl = 0;
  int nv = 0, nl = 0;
  const int first = a.first_row_at(t_start);
  for (int r = 0; r < a.rows; ++r) {
    const Segregation s = segregation_of_counts(cell_counts(a, r, out.cells), cell_counts(b, r, out.cells));
    out.time.push_back(a.time(r));
    out.vfd.push_back(s.vfd);
    out.vfd_random.push_back(s.vfd_random);
    out.lacey.push_back(s.lacey);
    out.lacey_variance.push_back(s.lacey_variance);
    out.lacey_variance_random.push_back(s.lacey_variance_random);
    if (r >= first && std::isfinite(s.vfd)) sv += s.vfd, sr += s.vfd_random, ++nv;
    if (r >= first && std::isfinite(s.lacey)) sl += s.lacey, ++nl;
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  out.vfd_mean = nv ? sv / nv : nan;
  out.vfd_random_mean = nv ? sr / nv : nan;
  out.lacey_mean = nl ? sl / nl : nan;
  // vfd_final: the mean over the last tenth of the window (at least one row), the state the run
  // ended in rather than its average.
  constexpr int kFinalShare = 10;
  const int window = a.rows - first;
  const int tail = std::max(1, window / kFinalShare);
  double st = 0;
  int nt = 0;
  for (int r = std::max(first, a.rows - tail); r < a.rows; ++r)
    if (std::isfinite(out.vfd[static_cast<std::size_t>(r)])) st += out.vfd[static_cast<std::size_t>(r)], ++nt;
  out.vfd_final = nt ? st / nt : nan;
  return out;
}

}  // namespace pipeflow::analysis
