#include "analysis/plot/voronoi.hpp"

#include <algorithm>
#include <cmath>

namespace pipeflow::plot {
namespace {

/// Keeps the part of a convex polygon where n . x <= c (Sutherland-Hodgman against one line).
std::vector<P2> clip(const std::vector<P2>& poly, P2 n, double c) {
  std::vector<P2> out;
  const std::size_t m = poly.size();
  for (std::size_t i = 0; i < m; ++i) {
    const P2 a = poly[i], b = poly[(i + 1) % m];
    const double da = n.x * a.x + n.y * a.y - c, db = n.x * b.x + n.y * b.y - c;
    if (da <= 0) out.push_back(a);
    if ((da < 0 && db > 0) || (da > 0 && db < 0)) {
      const double t = da / (da - db);
      out.push_back({a.x + t * (b.x - a.x), a.y + t * (b.y - a.y)});
    }
  }
  return out;
}

bool same(P2 a, P2 b) { return a.x == b.x && a.y == b.y; }

/// The half-plane of points nearer to p than to q: n . x <= c with n = q - p.
void bisector(P2 p, P2 q, P2& n, double& c) {
  n = {q.x - p.x, q.y - p.y};
  c = 0.5 * ((q.x * q.x + q.y * q.y) - (p.x * p.x + p.y * p.y));
}

}  // namespace

std::vector<std::vector<P2>> voronoi_cells(const std::vector<P2>& points) {
  std::vector<std::vector<P2>> cells(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    bool copy = false;
    for (std::size_t k = 0; k < i && !copy; ++k) copy = same(points[k], points[i]);
    if (copy) continue;
    std::vector<P2> poly = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
    for (std::size_t k = 0; k < points.size() && !poly.empty(); ++k) {
      if (k == i || same(points[k], points[i])) continue;
      P2 n;
      double c = 0;
      bisector(points[i], points[k], n, c);
      poly = clip(poly, n, c);
    }
    cells[i] = std::move(poly);
  }
  return cells;
}

std::vector<VoronoiEdge> voronoi_edges(const std::vector<P2>& points) {
  std::vector<VoronoiEdge> edges;
  const std::size_t n = points.size();
  for (std::size_t a = 0; a < n; ++a)
    for (std::size_t b = a + 1; b < n; ++b) {
      const P2 pa = points[a], pb = points[b];
      if (same(pa, pb)) continue;
      // The bisector m + t d, clipped to the square and to every other point's half-planes.
      const P2 m{0.5 * (pa.x + pb.x), 0.5 * (pa.y + pb.y)}, d{-(pb.y - pa.y), pb.x - pa.x};
      double lo = -INFINITY, hi = INFINITY;
      auto keep = [&](double coef, double rhs) {  // coef * t <= rhs
        if (coef > 0) hi = std::min(hi, rhs / coef);
        else if (coef < 0) lo = std::max(lo, rhs / coef);
        else if (rhs < 0) hi = -INFINITY;
      };
      keep(-d.x, m.x);        // x >= 0
      keep(d.x, 1 - m.x);     // x <= 1
      keep(-d.y, m.y);        // y >= 0
      keep(d.y, 1 - m.y);     // y <= 1
      for (std::size_t k = 0; k < n && lo < hi; ++k) {
        if (k == a || k == b) continue;
        P2 nn;
        double c = 0;
        bisector(pa, points[k], nn, c);  // nearer to a than to k (on the bisector: to b as well)
        keep(nn.x * d.x + nn.y * d.y, c - (nn.x * m.x + nn.y * m.y));
      }
      const double len = (hi - lo) * std::hypot(d.x, d.y);
      if (!(lo < hi) || len < 1e-9) continue;
      edges.push_back({a, b, {m.x + lo * d.x, m.y + lo * d.y}, {m.x + hi * d.x, m.y + hi * d.y}});
    }
  return edges;
}

}  // namespace pipeflow::plot
