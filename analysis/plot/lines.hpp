// Line figures: the fundamental diagram with the kinematic-wave prediction, and segregation over
// time of one run.
#pragma once
#include <string>
#include <vector>

#include "analysis/fundamental.hpp"
#include "analysis/plot/figure.hpp"  // Target
#include "analysis/segregation.hpp"

namespace pipeflow::plot {

struct FundamentalLine {
  std::string label;                          ///< e.g. "D/d = 5"
  std::vector<analysis::FundamentalRow> rows; ///< sorted by phi
  std::vector<double> q_err;                  ///< standard error per row [kg/s]
  std::vector<double> wave_speed;             ///< measured per row [m/s] (NaN: none)
  std::vector<bool> waves;                    ///< per row: the run is in the density_waves regime
};

struct FundamentalFacet {
  std::string title;
  std::vector<FundamentalLine> lines;
};

/// Top row: q(phi) with error bars per line; bottom row: c_kin = dq/dlambda (dashed, open
/// triangles) against the measured wave speed (filled circles: density_waves regime; open:
/// the pattern speed of runs in other regimes), one column per facet.
void render_fundamental(const Target& to, const std::string& title, const std::string& subtitle,
                        const std::vector<FundamentalFacet>& facets);

/// VFD(t) with its random-mixing floor, and Lacey's index M(t).
void render_segregation_time(const Target& to, const std::string& title, const std::string& subtitle,
                             const analysis::SegregationSeries& s);

}  // namespace pipeflow::plot
