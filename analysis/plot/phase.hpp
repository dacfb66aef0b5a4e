// Phase diagram: a scalar over two grid axes as a heat map of equal cells (one per grid value),
// one facet per value of a third axis, a shared colour bar, optional contours, markers for jammed
// runs and missing results, and arrows for the direction of density waves.
#pragma once
#include <string>
#include <vector>

#include "analysis/plot/figure.hpp"

namespace pipeflow::plot {

enum class CellMark { None, Jammed, Missing };

struct PhaseFacet {
  std::string title;                 ///< e.g. "pipe.texture = helix pitch 0.05"
  std::vector<std::string> xlevels;  ///< labels of the columns, left to right
  std::vector<std::string> ylevels;  ///< labels of the rows, bottom to top
  std::vector<double> values;        ///< ylevels.size() x xlevels.size(), row (y) major; NaN = none
  std::vector<CellMark> marks;       ///< same shape (empty: none)
  std::vector<int> direction;        ///< same shape: +1 waves with the flow (down arrow), -1 against
                                     ///< (up arrow), 0 none (empty: none)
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
};

void render_phase(const std::string& path, const PhaseFigure& f);

}  // namespace pipeflow::plot
