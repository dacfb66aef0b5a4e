// Phase diagram: a scalar over two grid axes as a heat map of equal cells (one per grid value),
// one facet per value of a third axis, a shared colour bar, optional contours, markers for jammed
// runs and missing results, and arrows for the direction of density waves. An irregular point
// set (a refined campaign) is drawn instead as nearest-point (Voronoi) cells on numeric axes
// scaled to [0, 1], with the sampled points as dots and the located boundary as a line.
#pragma once
#include <string>
#include <vector>

#include "analysis/plot/figure.hpp"

namespace pipeflow::plot {

enum class CellMark { None, Jammed, Missing };

/// One sampled point of an irregular point set (PhaseFacet::points).
struct PhasePoint {
  double x = 0, y = 0;   ///< axis values
  double value = 0;      ///< NaN = no result
  CellMark mark = CellMark::None;
  int direction = 0;     ///< as PhaseFacet::direction
  /// The boundary runs between neighbours whose categories differ (both non-empty), or, when
  /// PhaseFigure::boundary_step > 0, whose levels (both finite) differ by more than it.
  std::string category;
  double level = 0;
  bool missed_target = false;  ///< replicates: the seed-to-seed error stayed above the target
};

struct PhaseFacet {
  std::string title;                 ///< e.g. "pipe.texture = helix pitch 0.05"
  std::vector<std::string> xlevels;  ///< labels of the columns, left to right
  std::vector<std::string> ylevels;  ///< labels of the rows, bottom to top
  std::vector<double> values;        ///< ylevels.size() x xlevels.size(), row (y) major; NaN = none
  std::vector<CellMark> marks;       ///< same shape (empty: none)
  std::vector<int> direction;        ///< same shape: +1 waves with the flow (down arrow), -1 against
                                     ///< (up arrow), 0 none (empty: none)
  std::vector<bool> missed;          ///< same shape: replicates missed their error target (empty: none)
  /// Non-empty: an irregular point set, drawn as nearest-point cells on numeric axes (xlevels and
  /// ylevels then only size the layout, values/marks/direction are unused).
  std::vector<PhasePoint> points;
};

struct PhaseFigure {
  std::string title, subtitle;
  std::string xlabel, ylabel, metric_label;
  std::vector<PhaseFacet> facets;
  bool contours = false;
  bool annotate = true;           ///< print each cell's value when the cells are big enough
  bool fixed_range = false;
  double lo = 0, hi = 1;
  Colormap colormap = Colormap::Viridis;
  double boundary_step = 0;     ///< > 0: PhasePoint::level decides the boundary (see PhasePoint)
  std::string boundary_label;   ///< what the boundary line separates, for the legend ("" : no line)
  /// What the arrows mean, for the legend ("": density waves with / against the flow).
  std::string direction_legend;
  /// Non-empty: the values are category codes 0 .. size() - 1 (e.g. the flow regime), drawn with
  /// one colour each, a legend of named swatches instead of the colour bar, and the name in the cell.
  std::vector<std::string> categories;
};

void render_phase(const Target& to, const PhaseFigure& f);

}  // namespace pipeflow::plot
