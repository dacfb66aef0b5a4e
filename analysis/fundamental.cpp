#include "analysis/fundamental.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace pipeflow::analysis {

std::vector<double> finite_difference(const std::vector<double>& x, const std::vector<double>& y) {
  const std::size_t n = x.size();
  std::vector<double> d(n, std::numeric_limits<double>::quiet_NaN());
  if (n < 2 || y.size() != n) return d;
  d[0] = (y[1] - y[0]) / (x[1] - x[0]);
  d[n - 1] = (y[n - 1] - y[n - 2]) / (x[n - 1] - x[n - 2]);
  for (std::size_t i = 1; i + 1 < n; ++i) {
    const double hm = x[i] - x[i - 1], hp = x[i + 1] - x[i];
    d[i] = (hm * hm * y[i + 1] - hp * hp * y[i - 1] + (hp * hp - hm * hm) * y[i]) / (hm * hp * (hm + hp));
  }
  return d;
}

std::vector<FundamentalRow> fundamental_diagram(std::vector<FundamentalPoint> p) {
  std::sort(p.begin(), p.end(), [](const auto& a, const auto& b) { return a.phi < b.phi; });
  std::vector<double> phi, q, lam;
  for (const auto& x : p) phi.push_back(x.phi), q.push_back(x.q), lam.push_back(x.lambda);
  const auto dphi = finite_difference(phi, q);
  const auto dlam = finite_difference(lam, q);
  std::vector<FundamentalRow> out;
  for (std::size_t i = 0; i < p.size(); ++i) {
    FundamentalRow r{p[i].phi, p[i].q, p[i].lambda, dphi[i], dlam[i], 0};
    r.direction = dphi[i] > 0 ? 1 : dphi[i] < 0 ? -1 : 0;
    out.push_back(r);
  }
  return out;
}

}  // namespace pipeflow::analysis
