// Space-time diagram of density maps n(z, t) (paper Fig. 4): one panel per map stacked vertically,
// time along x [s], height z along y [m], a shared colour bar in 1/m.
#pragma once
#include <string>
#include <vector>

#include "analysis/plot/figure.hpp"  // Target
#include "analysis/space_time.hpp"

namespace pipeflow::plot {

struct SpacetimePanel {
  std::string title;  ///< e.g. "species 0 (d = 2.4 mm)"
  analysis::DensityMap map;
};

struct SpacetimeFigure {
  std::string title, subtitle;
  std::string value_label = "line number density n [1/m]";
  std::vector<SpacetimePanel> panels;
  /// Upper end of the colour scale; 0 = the 99th percentile of all values (so that a few dense
  /// bins do not wash the picture out).
  double vmax = 0;
};

void render_spacetime(const Target& to, const SpacetimeFigure& f);

}  // namespace pipeflow::plot
