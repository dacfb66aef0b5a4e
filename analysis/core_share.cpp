#include "analysis/core_share.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace pipeflow::analysis {

namespace {

struct Counts {
  double core = 0, total = 0;
};

/// Grains of one species in the disc w = rho^2 / R^2 < w_core, and in all.
Counts count(const DensityMap& n, int row, double length, double w_core) {
  Counts c;
  if (n.cols == 0 || !(n.dz > 0)) return c;
  const double r2 = n.cols * n.dz, per_bin = std::numbers::pi * n.dz * length, width = n.dz / r2;
  for (int j = 0; j < n.cols; ++j) {
    const double grains = n.at(row, j) * per_bin;
    const double lo = (n.z0 + j * n.dz) / r2 - 0.5 * width;
    c.total += grains;
    c.core += grains * std::clamp((w_core - lo) / width, 0.0, 1.0);
  }
  return c;
}

}  // namespace

CoreShare core_share_at(const DensityMap& small, const DensityMap& large, int row, const CoreGeometry& g) {
  if (small.rows != large.rows || small.cols != large.cols)
    throw std::invalid_argument("core share: the species maps differ in shape");
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double R = g.pipe_radius, Rc = R - 2 * g.d_large;
  if (!(Rc > 0)) return {nan, nan, nan};
  const double w_core = Rc * Rc / (R * R);
  const Counts s = count(small, row, g.length, w_core), l = count(large, row, g.length, w_core);
  const double vs = g.d_small * g.d_small * g.d_small, vl = g.d_large * g.d_large * g.d_large;
  const double fs = Rc * Rc / ((R - 0.5 * g.d_small) * (R - 0.5 * g.d_small));
  const double fl = Rc * Rc / ((R - 0.5 * g.d_large) * (R - 0.5 * g.d_large));
  CoreShare out{nan, nan, nan};
  const double es = s.total * fs, el = l.total * fl;  // expected core counts, uniform placement
  if (es + el > 0) {
    out.random = vs * es / (vs * es + vl * el);
    const double n = s.core + l.core, p = es / (es + el), m = vs * p + vl * (1 - p);
    if (n > 0) out.noise = vs * vl / (m * m) * std::sqrt(p * (1 - p) / n);
  }
  if (s.core + l.core > 0) out.share = vs * s.core / (vs * s.core + vl * l.core);
  return out;
}

}  // namespace pipeflow::analysis
