// Nearest-point (Voronoi) cells of a point set in the unit square, exactly: each cell is the
// square clipped by the half-planes of the bisectors to every other point, and the edge between
// two cells is the stretch of their bisector where both are nearest. Used by `plot phase` for an
// irregular (refined) point set, in the axes' normalised coordinates. O(n^2) for the cells,
// O(n^3) for the edges: meant for the few hundred points of a phase diagram.
#pragma once
#include <cstddef>
#include <vector>

namespace pipeflow::plot {

struct P2 {
  double x = 0, y = 0;
};

/// The cell of every point (a convex polygon, counter-clockwise; empty for the later copies of a
/// point given twice). Points must lie in [0, 1]^2.
std::vector<std::vector<P2>> voronoi_cells(const std::vector<P2>& points);

/// An edge shared by the cells of points a < b, from p to q.
struct VoronoiEdge {
  std::size_t a = 0, b = 0;
  P2 p, q;
};
/// Every edge of positive length between two cells (the neighbours of the diagram).
std::vector<VoronoiEdge> voronoi_edges(const std::vector<P2>& points);

}  // namespace pipeflow::plot
