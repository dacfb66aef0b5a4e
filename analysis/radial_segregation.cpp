#include "analysis/radial_segregation.hpp"

#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace pipeflow::analysis {

RadialMoments radial_moments(const DensityMap& n, int row, double length, double reach_w) {
  RadialMoments m;
  if (n.cols == 0 || !(n.dz > 0)) return m;
  const double r2 = n.cols * n.dz;                          // R^2 [m^2]
  const double per_bin = std::numbers::pi * n.dz * length;  // annulus volume [m^3]
  const double width = n.dz / r2;                           // bin width in w
  double c = 0, sw = 0, sww = 0, sheppard = 0;
  for (int j = 0; j < n.cols; ++j) {
    const double count = n.at(row, j) * per_bin;  // grains in bin j
    if (count == 0) continue;
    // The part of the bin the centres can reach: [lo, min(hi, reach_w)] (the whole bin if the
    // cut would leave nothing, e.g. grains pressed slightly into the wall beyond reach_w).
    const double lo = (n.z0 + j * n.dz) / r2 - 0.5 * width;
    const double hi = std::min(lo + width, reach_w);
    const double top = hi > lo ? hi : lo + width;
    const double w = 0.5 * (lo + top), h = top - lo;
    c += count;
    sw += count * w;
    sww += count * w * w;
    sheppard += count * h * h / 12;
  }
  m.count = c;
  if (!(c > 0)) return m;
  m.mean_w = sw / c;
  m.var_w = std::max(0.0, sww / c - m.mean_w * m.mean_w) + sheppard / c;  // Sheppard, per bin
  return m;
}

RadialSegregation radial_segregation_of(const RadialMoments& a, double reach_a, const RadialMoments& b,
                                        double reach_b, double R) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (!(a.count > 0) || !(b.count > 0) || !(reach_a > 0) || !(reach_b > 0)) return {nan, nan};
  // u = w R^2 / reach^2: scale factors per species.
  const double ka = R * R / (reach_a * reach_a), kb = R * R / (reach_b * reach_b);
  const double ua = ka * a.mean_w, ub = kb * b.mean_w;
  const double va = ka * ka * a.var_w, vb = kb * kb * b.var_w;
  const double n = a.count + b.count;
  const double u = (a.count * ua + b.count * ub) / n;
  const double pooled = (a.count * (va + (ua - u) * (ua - u)) + b.count * (vb + (ub - u) * (ub - u))) / n;
  RadialSegregation s;
  s.index = ua - ub;
  s.random = n > 1 ? std::sqrt(2 / std::numbers::pi * pooled * n / (n - 1) * (1 / a.count + 1 / b.count)) : nan;
  return s;
}

RadialSeries radial_segregation_series(const DensityMap& a, const DensityMap& b, const RadialGeometry& g,
                                       double t_start) {
  if (a.rows != b.rows || a.cols != b.cols)
    throw std::invalid_argument("radial segregation: the species maps differ in shape");
  RadialSeries out;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const int first = a.first_row_at(t_start);
  double si = 0, sr = 0;
  int n = 0;
  for (int r = 0; r < a.rows; ++r) {
    const double R2 = g.pipe_radius * g.pipe_radius;
    const RadialSegregation s = radial_segregation_of(
        radial_moments(a, r, g.length, g.reach_small * g.reach_small / R2), g.reach_small,
        radial_moments(b, r, g.length, g.reach_large * g.reach_large / R2), g.reach_large, g.pipe_radius);
    out.time.push_back(a.time(r));
    out.index.push_back(s.index);
    out.random.push_back(s.random);
    if (r >= first && std::isfinite(s.index) && std::isfinite(s.random)) si += s.index, sr += s.random, ++n;
  }
  out.index_mean = n ? si / n : nan;
  out.random_mean = n ? sr / n : nan;
  return out;
}

}  // namespace pipeflow::analysis
