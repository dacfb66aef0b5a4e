// Reading a campaign's results for figures: the wide table, grid levels and their labels, the
// selection of runs (--where), units of known names, and the text of the fixed parameters.
#pragma once
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "analysis/plot/lines.hpp"
#include "db/store.hpp"
#include "engine/json_reader.hpp"

namespace pipeflow {

/// A missing value in a figure's table (a run not done, a result not stored).
inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct CampaignData {
  std::string name;
  std::vector<std::string> axes;
  /// Store::campaign_table; for a campaign with replicates its aggregate over seeds (one row per
  /// point, sweep/replicate_table.hpp), and initial.seed is then not among `axes`.
  db::Table table;
  Json spec;  ///< the campaign's spec as registered
  std::map<std::string, std::string> params;  ///< run_id -> params_json
  std::map<std::string, std::string> stop_reason;
  /// Column index of a name, or -1.
  int column(const std::string& name) const;
  /// The result names (columns after `state`).
  std::vector<std::string> metrics() const;
};

/// Loads a campaign (with replicates: aggregated over seeds); an empty name means the only
/// campaign. Throws InputError naming --campaign.
CampaignData load_campaign_data(const db::Reader& store, const std::string& name, const std::string& db_path);

/// Human label of a grid value: numbers as %g, texture objects as "helix pitch=0.05", text as is.
std::string value_label(const db::Value& v);
/// Short label of a wall texture's JSON: "none", "helix 50 mm", "rings 25 mm", "random 522", ...
std::string texture_text(const Json& texture);
/// Numeric value of a cell (NaN if not a number).
double value_number(const db::Value& v);

/// A filtered view: row indices that satisfy every --where "path=value" and the distinct labels
/// of each axis over them (numbers sorted ascending, others in order of appearance).
struct Selection {
  std::vector<std::size_t> rows;
  std::map<std::string, std::vector<std::string>> levels;
};
/// Checks that every axis in `used` is an axis of the campaign (the option name is given for the
/// error), applies `where`, and requires every other axis to have one value left (else an
/// InputError telling to fix it with --where or to use it as --facet).
Selection select_runs(const CampaignData& c, const std::vector<std::pair<std::string, std::string>>& used,
                      const std::vector<std::string>& where);

/// Label of the axis with its unit, e.g. "volume fraction phi [-]".
std::string axis_title(const std::string& path);
/// Label of a result with its unit, in words where known, e.g. "mass flux [kg/s]".
std::string metric_title(const std::string& name);
/// Words without units: "volume fraction phi", "VFD over its random-mixture floor" (the key itself
/// where none are known).
std::string axis_words(const std::string& path);
std::string metric_words(const std::string& name);
/// "<metric> over <x> and <y>" in words: the title of a phase diagram.
std::string phase_what(const std::string& metric, const std::string& x, const std::string& y);

/// "fixed: L = 0.1 m, d = 2.4 mm, ..., pipe.texture = none" for the subtitle: the base parameters
/// of the first selected run that are not in `varying`, and every axis with one level.
std::string fixed_text(const CampaignData& c, const Selection& s, const std::vector<std::string>& varying);

/// The number in a row's result column (NaN if missing or NULL).
double cell_number(const CampaignData& c, std::size_t row, const std::string& column);
/// The label of a row's value on `axis` (value_label).
std::string run_label(const CampaignData& c, std::size_t row, const std::string& axis);
/// Whether a row's run is done.
bool is_done(const CampaignData& c, std::size_t row);

/// The fundamental diagram of a selection (`plot fundamental`): q(phi) over `x` per level of
/// `group` ("" for one line), one panel per level of `facet_axis` ("" for one), with dq/dphi, the
/// kinematic-wave speed and direction (analysis::fundamental_diagram), the measured wave speed and
/// regime of each run, and the error of `metric` from <metric without _mean>_stderr; `csv` is the
/// same as a table (header facet,group,phi,q,q_stderr,line_mass_density,dq_dphi,c_kinematic,
/// predicted_direction,wave_speed,regime).
struct FundamentalTable {
  std::vector<plot::FundamentalFacet> facets;
  std::string csv;
};
FundamentalTable fundamental_table(const CampaignData& c, const Selection& s, const std::string& x,
                                   const std::string& group, const std::string& facet_axis, const std::string& metric);

}  // namespace pipeflow
