// The figures `pipeflow plot phase | fundamental | vfd` draw from a campaign, as functions that
// `pipeflow report` calls as well: one code path for a figure wherever it is written.
#pragma once
#include <string>
#include <vector>

#include "analysis/plot/phase.hpp"
#include "cli/plot_data.hpp"

namespace pipeflow {

/// Refuses an --out name whose format is unknown or whose folder does not exist (InputError).
void check_out(const std::string& out);
/// Refuses a metric that is not a result column of the campaign (InputError naming `option`).
void require_metric(const CampaignData& c, const std::string& metric, const char* option = "--metric");

struct PhaseOptions {
  std::string db, campaign, x, y, metric = "mass_flux_mean", facet, out;
  std::vector<std::string> where;
  bool contours = false, no_values = false, no_arrows = false;
  std::string range;
  /// auto: nearest-point cells when the point set is not a full grid of two numeric axes (a
  /// refined campaign), else equal grid cells; grid; voronoi.
  std::string cells = "auto";
  std::string csv;  ///< also write the cells (panel,x,y,value) to this file
  /// The result whose changes the boundary line marks in nearest-point cells: "" = the refine
  /// block's `by` (none without one), "none", regime_name, or a numeric result.
  std::string boundary;
};

/// Draws the phase diagram of `metric` (what: the title's words) to `to` (o.out for `plot phase`,
/// PNG bytes for the report); returns the line `plot phase` prints ("wrote o.out (...)").
std::string write_phase(const db::Reader& store, const PhaseOptions& o, const std::string& metric, const std::string& what,
                        const plot::Target& to);

struct FundamentalOptions {
  std::string db, campaign, x = "volume_fraction", group, facet, metric = "mass_flux_mean", out, csv;
  std::vector<std::string> where;
};
/// Draws the fundamental diagram to `to` (o.out for `plot fundamental`, PNG bytes for the report);
/// returns its table as CSV.
std::string write_fundamental(const db::Reader& store, const FundamentalOptions& o, const plot::Target& to);

}  // namespace pipeflow
