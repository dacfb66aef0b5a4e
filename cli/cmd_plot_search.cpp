// `pipeflow plot across` and `pipeflow plot radial`: the figures of a search that spans several
// campaigns (docs/analysis.md, "Figures of the segregation search"). `across` draws a result
// (mean over the seeds) with one row per campaign and one column per value of a grid axis, one
// panel per result; `radial` draws the time-averaged radial profile of each species of some runs.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <sstream>

#include <CLI/CLI.hpp>

#include "analysis/plot/phase.hpp"
#include "cli/commands.hpp"
#include "cli/common.hpp"
#include "cli/plot_data.hpp"
#include "cli/plot_figures.hpp"
#include "engine/scene_error.hpp"

namespace pipeflow {

namespace {

/// Column label of a grid value. A texture is abbreviated (plain, h<pitch mm> for a helix,
/// r<pitch mm> for rings, rnd for random) and, when its grain diameter is set, says whether that is
/// the campaign's largest ("L") or smallest ("S") grain diameter, else the diameter in mm; so that
/// the columns of campaigns with different grain sizes line up.
std::string level_label(const db::Value& v, double d_small, double d_large) {
  const auto* text = std::get_if<std::string>(&v);
  const Json j = text ? Json::parse(*text, nullptr, false) : Json();
  if (!j.is_object() || !j.contains("kind") || !j["kind"].is_string()) return value_label(v);
  const std::string kind = j["kind"].get<std::string>();
  char buf[64];
  const double pitch = j.contains("pitch") && j["pitch"].is_number() ? 1e3 * j["pitch"].get<double>() : kNaN;
  if (kind == "none") return "plain";
  if (kind == "helix") std::snprintf(buf, sizeof buf, "h%g", pitch);
  else if (kind == "rings") std::snprintf(buf, sizeof buf, "r%g", pitch);
  else std::snprintf(buf, sizeof buf, "rnd");
  std::string label = buf;
  if (j.contains("grain_diameter") && j["grain_diameter"].is_number()) {
    const double dg = j["grain_diameter"].get<double>();
    if (std::fabs(dg - d_large) < 1e-12) label += " L";
    else if (std::fabs(dg - d_small) < 1e-12) label += " S";
    else {
      std::snprintf(buf, sizeof buf, " %gmm", 1e3 * dg);
      label += buf;
    }
  }
  return label;
}

/// Smallest and largest grain diameter of a campaign's base scene [m] (Table I's 2.4 mm if none).
std::pair<double, double> grain_sizes(const CampaignData& c) {
  double lo = 0.0024, hi = 0.0024;
  if (c.spec.contains("base") && c.spec["base"].contains("species") && c.spec["base"]["species"].is_array()) {
    bool first = true;
    for (const auto& sp : c.spec["base"]["species"]) {
      const double d = sp.contains("diameter") && sp["diameter"].is_number() ? sp["diameter"].get<double>() : 0.0024;
      lo = first ? d : std::min(lo, d);
      hi = first ? d : std::max(hi, d);
      first = false;
    }
  }
  return {lo, hi};
}

struct AcrossOptions {
  std::string db, x, out, title, bar_label, csv;
  std::vector<std::string> campaigns, labels, metrics;
  std::string range;
  bool growth = false, no_values = false;
};

/// Mean of `metric` over the done runs of each level of `x` (every other axis, e.g. the seed,
/// averaged); with `growth`, the sign of the mean slope of the index where it is beyond two
/// standard errors (the slope and its error are the metric's base name + _slope, _slope_stderr).
struct LevelMeans {
  std::vector<std::string> levels;
  std::map<std::string, std::pair<double, int>> mean;  ///< level -> (mean, direction)
  std::map<std::string, int> count;                    ///< level -> done runs with the result
};

LevelMeans level_means(const CampaignData& c, const std::string& x, const std::string& metric, bool growth) {
  const int xc = c.column(x);
  if (xc < 0) throw InputError({{"--x", x, "not a grid axis of campaign " + c.name}});
  if (c.column(metric) < 0) throw InputError({{"--metric", metric, "not a result of campaign " + c.name}});
  const std::string suffix = "_last_third_over_floor";
  const std::string base = metric.size() > suffix.size() && metric.ends_with(suffix)
                               ? metric.substr(0, metric.size() - suffix.size())
                               : "";
  struct Acc {
    double sum = 0, slope = 0, var = 0;
    int n = 0, ns = 0;
  };
  std::map<std::string, Acc> acc;
  LevelMeans out;
  const auto [d_small, d_large] = grain_sizes(c);
  for (std::size_t row = 0; row < c.table.rows.size(); ++row) {
    const std::string level = level_label(c.table.rows[row][static_cast<std::size_t>(xc)], d_small, d_large);
    if (std::find(out.levels.begin(), out.levels.end(), level) == out.levels.end()) out.levels.push_back(level);
    if (!is_done(c, row)) continue;
    const double v = cell_number(c, row, metric);
    if (!std::isfinite(v)) continue;
    Acc& a = acc[level];
    a.sum += v;
    ++a.n;
    if (growth && !base.empty()) {
      const double s = cell_number(c, row, base + "_slope"), e = cell_number(c, row, base + "_slope_stderr");
      if (std::isfinite(s) && std::isfinite(e)) {
        a.slope += s;
        a.var += e * e;
        ++a.ns;
      }
    }
  }
  for (const auto& [level, a] : acc) {
    int dir = 0;
    if (a.ns > 0) {
      // Mean slope over the seeds and its standard error sqrt(sum se^2) / n.
      const double slope = a.slope / a.ns, se = std::sqrt(a.var) / a.ns;
      if (slope > 2 * se) dir = -1;  // an up arrow: the index grows
      else if (slope < -2 * se) dir = +1;
    }
    out.mean[level] = {a.n > 0 ? a.sum / a.n : kNaN, dir};
    out.count[level] = a.n;
  }
  return out;
}

void plot_across(const AcrossOptions& o) {
  check_out(o.out);
  const auto& names = o.campaigns;
  auto labels = o.labels;
  if (!labels.empty() && labels.size() != names.size())
    throw InputError({{"--labels", std::to_string(labels.size()) + " labels",
                       "needs one label per campaign (" + std::to_string(names.size()) + ")"}});
  if (labels.empty()) labels = names;
  db::Reader store = open_results_to_read(o.db);
  std::vector<CampaignData> data;
  for (const auto& n : names) data.push_back(load_campaign_data(store, n, o.db));
  plot::PhaseFigure f;
  std::string joined;
  for (const auto& n : names) joined += (joined.empty() ? "" : ",") + n;
  f.title = o.title.empty() ? "across campaigns: " + joined : o.title;
  f.subtitle = "mean over the seeds of each point";
  if (o.growth) f.subtitle += "; arrow up = the index grows (mean slope > 2 standard errors), down = it falls";
  f.xlabel = axis_title(o.x);
  if (o.x == "pipe.texture")
    f.subtitle += "; h = helix, r = rings (pitch in mm), rnd = random; texture grains L = large, S = small grain size";
  f.ylabel = "campaign";
  f.metric_label = !o.bar_label.empty() ? o.bar_label : o.metrics.size() == 1 ? metric_title(o.metrics[0]) : "value";
  f.direction_legend = "arrow up = the index grows over the run (slope > 2 standard errors), down = it falls";
  if (!o.range.empty()) {
    if (std::sscanf(o.range.c_str(), "%lf:%lf", &f.lo, &f.hi) != 2 || !(f.lo < f.hi))
      throw InputError({{"--range", o.range, "expected LO:HI with LO < HI"}});
    f.fixed_range = true;
  }
  f.annotate = !o.no_values;
  std::ostringstream table;
  table.precision(17);
  table << "campaign,label,level,metric,mean,runs,growth\n";
  for (const auto& metric : o.metrics) {
    plot::PhaseFacet facet;
    facet.title = metric;
    std::vector<LevelMeans> rows;
    for (const auto& c : data) rows.push_back(level_means(c, o.x, metric, o.growth));
    for (const auto& r : rows)
      for (const auto& l : r.levels)
        if (std::find(facet.xlevels.begin(), facet.xlevels.end(), l) == facet.xlevels.end()) facet.xlevels.push_back(l);
    facet.ylevels = labels;
    for (std::size_t k = 0; k < rows.size(); ++k) {
      const LevelMeans& r = rows[k];
      for (const auto& l : facet.xlevels) {
        if (const auto it = r.mean.find(l); it != r.mean.end())
          table << names[k] << ',' << labels[k] << ",\"" << l << "\"," << metric << ',' << it->second.first << ','
                << r.count.at(l) << ',' << -it->second.second << '\n';
        const auto it = r.mean.find(l);
        facet.values.push_back(it == r.mean.end() ? kNaN : it->second.first);
        facet.direction.push_back(it == r.mean.end() ? 0 : it->second.second);
        facet.marks.push_back(it == r.mean.end() ? plot::CellMark::Missing : plot::CellMark::None);
      }
    }
    f.facets.push_back(std::move(facet));
  }
  plot::render_phase(o.out, f);
  if (!o.csv.empty()) write_output_file("--csv", o.csv, table.str());
  std::printf("wrote %s (%zu panels, %zu campaigns)\n", o.out.c_str(), f.facets.size(), names.size());
}

struct RadialOptions {
  std::string db, out, csv;
  std::vector<std::string> runs, labels;
  double from = 2.0 / 3.0;
  bool overlay = false;
};

/// The time-averaged profile of one species: x = rho / R at the bins' centres in rho^2, y = n_s over
/// its mean over the section (1 = as dense as on average).
struct Profile {
  std::vector<double> x, y;
};

Profile radial_profile(const db::SpaceTimeMap& m, double from) {
  Profile p;
  const int r0 = static_cast<int>(std::floor(from * m.rows));
  std::vector<double> mean(static_cast<std::size_t>(m.cols), 0.0);
  for (int r = r0; r < m.rows; ++r)
    for (int b = 0; b < m.cols; ++b)
      mean[static_cast<std::size_t>(b)] += m.data[static_cast<std::size_t>(r) * static_cast<std::size_t>(m.cols) + static_cast<std::size_t>(b)];
  double section = 0;
  for (double v : mean) section += v / m.cols;
  for (int b = 0; b < m.cols; ++b) {
    p.x.push_back(std::sqrt((b + 0.5) / m.cols));  // equal-area bins: centre in rho^2
    p.y.push_back(section > 0 ? mean[static_cast<std::size_t>(b)] / section : kNaN);
  }
  return p;
}

void plot_radial(const RadialOptions& o) {
  check_out(o.out);
  if (!(o.from >= 0 && o.from < 1)) throw InputError({{"--from", std::to_string(o.from), "must lie in [0, 1)"}});
  const auto& labels = o.labels;
  if (!labels.empty() && labels.size() != o.runs.size())
    throw InputError({{"--labels", std::to_string(labels.size()) + " labels",
                       "needs one label per --run (" + std::to_string(o.runs.size()) + ")"}});
  db::Reader store = open_results_to_read(o.db);
  const std::string ylabel = "n_s(r) / mean over the section";
  std::vector<plot::Panel> panels;
  std::ostringstream table;
  table << "run,label,species,diameter_m,rho_over_R,density_over_mean\n";
  int colour = 0;
  for (std::size_t k = 0; k < o.runs.size(); ++k) {
    const StoredRun run = load_done_run(store, o.runs[k], o.db);
    const std::string label = labels.empty() ? "run " + o.runs[k] : labels[k];
    if (!o.overlay || panels.empty())
      panels.push_back(plot::Panel{o.overlay ? "" : label, "radius r / R", ylabel, {}, false});
    if (!o.overlay) colour = 0;
    for (std::size_t s = 0; s < run.scene.species.size(); ++s) {
      const auto it = std::find_if(run.maps.begin(), run.maps.end(),
                                   [&](const db::SpaceTimeMap& m) { return m.name == "radial_s" + std::to_string(s); });
      if (it == run.maps.end()) throw InputError({{"--run", o.runs[k], "run has no radial profiles (stored before them)"}});
      const Profile p = radial_profile(*it, o.from);
      const double d = run.scene.species[s].diameter;
      char name[96];
      std::snprintf(name, sizeof name, "%s%s grains of %g mm", o.overlay ? label.c_str() : "", o.overlay ? ":" : "", 1e3 * d);
      // Overlaid runs: one colour per run, the species told apart by the line (solid: first).
      plot::Series line{name, p.x, p.y, {}, plot::category_colour(colour), true, o.overlay && s > 0, plot::Marker::None};
      if (!o.overlay) ++colour;
      panels.back().series.push_back(std::move(line));
      for (std::size_t b = 0; b < p.x.size(); ++b)
        table << o.runs[k] << ',' << csv_cell(label) << ',' << s << ',' << d << ',' << p.x[b] << ',' << p.y[b] << '\n';
    }
    if (o.overlay) ++colour;
  }
  const std::string title = "radial profile of each species, time-averaged over the last " +
                            std::to_string(static_cast<int>(std::lround(100 * (1 - o.from)))) + " % of each run";
  const std::string subtitle =
      "density at radius r over the species' mean over the cross-section: above 1 = the species is enriched there "
      "(bins of equal cross-section area; a grain's centre reaches r = R - d/2)";
  // Panels of one run each, at most three a row at render_panels' usual size; the overlay, one
  // panel that holds every run, larger.
  constexpr int kColumns = 3;
  constexpr double kPanelW = 420, kPanelH = 300, kOverlayW = 640, kOverlayH = 360;  // [pt]
  const int columns = std::min<int>(kColumns, static_cast<int>(panels.size()));
  plot::render_panels(o.out, title, subtitle, panels, columns, o.overlay ? kOverlayW : kPanelW,
                      o.overlay ? kOverlayH : kPanelH);
  if (!o.csv.empty()) write_output_file("--csv", o.csv, table.str());
  std::printf("wrote %s (%zu runs)\n", o.out.c_str(), o.runs.size());
}

}  // namespace

void add_across_plot_command(CLI::App* plot) {
  auto o = std::make_shared<AcrossOptions>();
  auto* cmd = plot->add_subcommand("across",
                                   "Results across campaigns: one row per campaign, one column per value of a grid "
                                   "axis, one panel per result (mean over the other axes, e.g. seeds)");
  cmd->add_option("--db", o->db, "Results database")->required();
  cmd->add_option("--campaigns", o->campaigns, "Campaigns, comma-separated: the rows, bottom to top")
      ->required()
      ->delimiter(',');
  cmd->add_option("--labels", o->labels, "Row labels, comma-separated (default: the campaign names)")->delimiter(',');
  cmd->add_option("--title", o->title, "Figure title (default: the campaign names)");
  cmd->add_option("--bar-label", o->bar_label, "Label of the colour bar (default: the metric, or \"value\" for several)");
  cmd->add_option("--x", o->x, "Grid axis along x, e.g. pipe.texture")->required();
  cmd->add_option("--metric", o->metrics, "Result to draw, one panel each (repeatable)")->required();
  cmd->add_flag("--growth", o->growth,
                "Mark where an index's slope over the run (<index>_slope, _slope_stderr) exceeds two standard errors");
  cmd->add_option("--range", o->range, "Colour range LO:HI (default: the data's)");
  cmd->add_flag("--no-values", o->no_values, "Do not print the value in each cell");
  cmd->add_option("--csv", o->csv,
                  "Also write the cells as a table: campaign,label,level,metric,mean,runs,growth (+1 grows, -1 falls)");
  cmd->add_option("--out", o->out, "Output file (.png, .svg or .pdf)")->required();
  cmd->callback([o]() { plot_across(*o); });
}

void add_radial_plot_command(CLI::App* plot) {
  auto o = std::make_shared<RadialOptions>();
  auto* cmd = plot->add_subcommand("radial", "Radial profile n_s(r) of each species as lines, time-averaged, of one or more runs");
  cmd->add_option("--db", o->db, "Results database")->required();
  cmd->add_option("--run", o->runs, "Run id, one panel each (repeatable)")->required();
  cmd->add_option("--labels", o->labels, "Panel titles, comma-separated (default: the run ids)")->delimiter(',');
  cmd->add_option("--from", o->from, "Average from this fraction of the run to its end (default 2/3: the last third)");
  cmd->add_flag("--overlay", o->overlay, "All runs in one panel (a colour per run, the second species dashed)");
  cmd->add_option("--csv", o->csv, "Also write the profiles: run,label,species,diameter_m,rho_over_R,density_over_mean");
  cmd->add_option("--out", o->out, "Output file (.png, .svg or .pdf)")->required();
  cmd->callback([o]() { plot_radial(*o); });
}

}  // namespace pipeflow
