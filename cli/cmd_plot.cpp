// `pipeflow plot phase | fundamental | spacetime | vfd`: figures from a results database (PNG, SVG
// or PDF by the --out extension; docs/analysis.md).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <sstream>

#include "analysis/fundamental.hpp"
#include "analysis/regime.hpp"
#include "analysis/segregation.hpp"
#include "analysis/plot/lines.hpp"
#include "analysis/plot/phase.hpp"
#include "analysis/plot/spacetime.hpp"
#include "db/store.hpp"
#include "engine/scene.hpp"
#include "engine/scene_error.hpp"
#include "cli/commands.hpp"
#include "cli/common.hpp"
#include "cli/plot_data.hpp"
#include "sweep/derived_results.hpp"

namespace pipeflow {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

void check_out(const std::string& out) {
  try {
    plot::format_of(out);
  } catch (const std::invalid_argument&) {
    throw InputError({{"--out", out, "unknown picture format (use a .png, .svg or .pdf name)"}});
  }
  const auto parent = std::filesystem::path(out).parent_path();
  if (!parent.empty() && !std::filesystem::is_directory(parent))
    throw InputError({{"--out", out, "folder " + parent.string() + " does not exist"}});
}

void require_metric(const CampaignData& c, const std::string& metric, const char* option = "--metric") {
  if (c.column(metric) >= 0 && c.column(metric) > c.column("state")) return;
  std::string known;
  for (const auto& m : c.metrics()) known += (known.empty() ? "" : ", ") + m;
  throw InputError({{option, metric, "no such result in campaign " + c.name + " (results: " +
                                         (known.empty() ? "none yet: no run is done" : known) + ")"}});
}

std::size_t index_of(const std::vector<std::string>& v, const std::string& x) {
  return static_cast<std::size_t>(std::find(v.begin(), v.end(), x) - v.begin());
}

/// A heat map of `metric` over x, y, faceted by `facet` ("" = one facet).
plot::PhaseFigure phase_figure(const CampaignData& c, const Selection& s, const std::string& x, const std::string& y,
                               const std::string& facet, const std::string& metric, bool arrows) {
  plot::PhaseFigure f;
  f.xlabel = axis_title(x);
  f.ylabel = axis_title(y);
  f.metric_label = metric_title(metric);
  const std::vector<std::string> facets = facet.empty() ? std::vector<std::string>{""} : s.levels.at(facet);
  const auto& xl = s.levels.at(x);
  const auto& yl = s.levels.at(y);
  for (const auto& fv : facets) {
    plot::PhaseFacet p;
    p.title = facet.empty() ? "" : facet + " = " + fv;
    p.xlevels = xl;
    p.ylevels = yl;
    const std::size_t n = xl.size() * yl.size();
    p.values.assign(n, kNaN);
    p.marks.assign(n, plot::CellMark::Missing);
    p.direction.assign(n, 0);
    for (auto r : s.rows) {
      if (!facet.empty() && run_label(c, r, facet) != fv) continue;
      const std::size_t k = index_of(yl, run_label(c, r, y)) * xl.size() + index_of(xl, run_label(c, r, x));
      if (!is_done(c, r)) continue;
      const double v = cell_number(c, r, metric);
      p.values[k] = v;
      const auto reg = analysis::regime_from_code(cell_number(c, r, "regime"));
      const std::string id = std::get<std::string>(c.table.rows[r][0]);
      const bool jammed = (reg && *reg == analysis::Regime::Jammed) || c.stop_reason.at(id) == "jammed";
      p.marks[k] = jammed ? plot::CellMark::Jammed : std::isfinite(v) ? plot::CellMark::None : plot::CellMark::Missing;
      const double w = cell_number(c, r, "wave_speed");
      if (arrows && reg && *reg == analysis::Regime::DensityWaves && std::isfinite(w) && w != 0) p.direction[k] = w > 0 ? 1 : -1;
    }
    f.facets.push_back(std::move(p));
  }
  double lo = 0, hi = 0;
  std::vector<double> all;
  for (const auto& p : f.facets) all.insert(all.end(), p.values.begin(), p.values.end());
  plot::finite_range(all, lo, hi);
  if (lo < 0 && hi > 0) {  // signed metric: diverging colours, symmetric about 0
    f.colormap = plot::Colormap::Diverging;
    f.fixed_range = true;
    f.hi = std::max(-lo, hi);
    f.lo = -f.hi;
  }
  return f;
}

struct PhaseOptions {
  std::string db, campaign, x, y, metric = "mass_flux_mean", facet, out;
  std::vector<std::string> where;
  bool contours = false, no_values = false, no_arrows = false;
  std::string range;
};

// The options every plot kind shares, declared once.
void add_db_option(CLI::App* cmd, std::string& db) {
  cmd->add_option("--db", db, "Results database")->required();
}
void add_campaign_option(CLI::App* cmd, std::string& campaign) {
  cmd->add_option("--campaign", campaign, "Campaign (default: the only one)");
}
void add_facet_where_options(CLI::App* cmd, std::string& facet, std::vector<std::string>& where,
                             const char* facet_help = "Grid axis: one panel per value") {
  cmd->add_option("--facet", facet, facet_help);
  cmd->add_option("--where", where, "Fix another grid axis: PATH=VALUE (repeatable)");
}
void add_out_option(CLI::App* cmd, std::string& out) {
  cmd->add_option("--out", out, "Output file (.png, .svg or .pdf)")->required();
}

void add_common(CLI::App* cmd, PhaseOptions& o, bool metric) {
  add_db_option(cmd, o.db);
  add_campaign_option(cmd, o.campaign);
  cmd->add_option("--x", o.x, "Grid axis along x, e.g. volume_fraction")->required();
  cmd->add_option("--y", o.y, "Grid axis along y, e.g. pipe.aspect_ratio");
  if (metric) cmd->add_option("--metric", o.metric, "Scalar result to colour by (default mass_flux_mean)");
  add_facet_where_options(cmd, o.facet, o.where);
  cmd->add_flag("--contours", o.contours, "Draw contour lines at the colour-bar ticks");
  cmd->add_flag("--no-values", o.no_values, "Do not print the value in each cell");
  cmd->add_flag("--no-arrows", o.no_arrows, "No density-wave direction arrows");
  cmd->add_option("--range", o.range, "Colour range LO:HI (default: the data's)");
  add_out_option(cmd, o.out);
}

void apply_range(plot::PhaseFigure& f, const std::string& range) {
  if (range.empty()) return;
  double lo = 0, hi = 0;
  char extra = 0;
  if (std::sscanf(range.c_str(), "%lf:%lf%c", &lo, &hi, &extra) != 2 || !(hi > lo))
    throw InputError({{"--range", range, "expected LO:HI with LO < HI, e.g. 0:1"}});
  f.fixed_range = true;
  f.lo = lo;
  f.hi = hi;
}

void plot_phase(const PhaseOptions& o, const std::string& metric, const std::string& what) {
  check_out(o.out);
  if (o.y.empty()) throw InputError({{"--y", "", "a phase diagram needs a second grid axis (--y)"}});
  db::Reader store = open_results_to_read(o.db);
  const CampaignData c = load_campaign_data(store, o.campaign, o.db);
  require_metric(c, metric);
  std::vector<std::pair<std::string, std::string>> used = {{"--x", o.x}, {"--y", o.y}};
  if (!o.facet.empty()) used.push_back({"--facet", o.facet});
  const Selection s = select_runs(c, used, o.where);
  plot::PhaseFigure f = phase_figure(c, s, o.x, o.y, o.facet, metric, !o.no_arrows);
  f.contours = o.contours;
  f.annotate = !o.no_values;
  apply_range(f, o.range);
  f.title = "campaign " + c.name + ": " + what;
  f.subtitle = fixed_text(c, s, {o.x, o.y, o.facet});
  plot::render_phase(o.out, f);
  std::printf("wrote %s (%s over %s x %s, %zu runs)\n", o.out.c_str(), metric.c_str(), o.x.c_str(), o.y.c_str(), s.rows.size());
}

std::string scene_text(const Scene& s) {
  char buf[256];
  const std::string tex = texture_text(scene_to_json(s)["pipe"]["texture"]);
  std::string species;
  for (const auto& sp : s.species) {
    std::snprintf(buf, sizeof buf, "%s%g mm", species.empty() ? "" : " + ", 1e3 * sp.diameter);
    species += buf;
  }
  std::snprintf(buf, sizeof buf, "phi = %g, D/d = %g, L = %g m, texture %s, d = %s", s.volume_fraction,
                s.pipe.aspect_ratio, s.pipe.length, tex.c_str(), species.c_str());
  return buf;
}


void add_phase_plot_command(CLI::App* plot) {
  auto o = std::make_shared<PhaseOptions>();
  auto* cmd = plot->add_subcommand("phase", "Heat map of a scalar result over two grid axes (faceted by a third)");
  add_common(cmd, *o, true);
  cmd->callback([o]() { plot_phase(*o, o->metric, o->metric + " over " + o->x + " and " + o->y); });
}

void add_fundamental_plot_command(CLI::App* plot) {
  struct O { std::string db, campaign, x = "volume_fraction", group, facet, metric = "mass_flux_mean", out, csv; std::vector<std::string> where; };
  auto o = std::make_shared<O>();
  auto* cmd = plot->add_subcommand("fundamental",
                                   "Fundamental diagram q(phi) per group, dq/dphi and the kinematic-wave prediction "
                                   "against the measured wave speed; prints the table");
  add_db_option(cmd, o->db);
  add_campaign_option(cmd, o->campaign);
  cmd->add_option("--x", o->x, "Grid axis of the volume fraction (default volume_fraction)");
  cmd->add_option("--group", o->group, "Grid axis: one line per value (default pipe.aspect_ratio if it is an axis)");
  add_facet_where_options(cmd, o->facet, o->where, "Grid axis: one column of panels per value");
  cmd->add_option("--metric", o->metric, "Flux result (default mass_flux_mean; its error: <metric without _mean>_stderr)");
  cmd->add_option("--csv", o->csv, "Also write the table as CSV to this file");
  add_out_option(cmd, o->out);
  cmd->callback([o]() {
    check_out(o->out);
    db::Reader store = open_results_to_read(o->db);
    const CampaignData c = load_campaign_data(store, o->campaign, o->db);
    require_metric(c, o->metric);
    std::string group = o->group;
    if (group.empty() && std::find(c.axes.begin(), c.axes.end(), "pipe.aspect_ratio") != c.axes.end() &&
        o->x != "pipe.aspect_ratio" && o->facet != "pipe.aspect_ratio")
      group = "pipe.aspect_ratio";
    std::vector<std::pair<std::string, std::string>> used = {{"--x", o->x}};
    if (!group.empty()) used.push_back({"--group", group});
    if (!o->facet.empty()) used.push_back({"--facet", o->facet});
    const Selection s = select_runs(c, used, o->where);
    const FundamentalTable t = fundamental_table(c, s, o->x, group, o->facet, o->metric);
    std::vector<std::string> varying = {o->x, group, o->facet};
    plot::render_fundamental(o->out, "campaign " + c.name + ": fundamental diagram " + o->metric + "(" + o->x + ")",
                             fixed_text(c, s, varying) + (fixed_text(c, s, varying).empty() ? "" : "; ") +
                                 "filled circles: measured wave speed of runs in the density_waves regime",
                             t.facets);
    std::cout << t.csv;
    if (!o->csv.empty()) {
      std::ofstream f(o->csv);
      if (!(f << t.csv)) throw InputError({{"--csv", o->csv, "cannot write"}});
    }
    std::fprintf(stderr, "wrote %s\n", o->out.c_str());
  });
}

void add_spacetime_plot_command(CLI::App* plot) {
  struct O { std::string db, run, out; int species = -1; double vmax = 0; };
  auto o = std::make_shared<O>();
  auto* cmd = plot->add_subcommand("spacetime", "Space-time density maps n_s(z, t) of one run (paper Fig. 4)");
  add_db_option(cmd, o->db);
  cmd->add_option("--run", o->run, "Run id")->required();
  cmd->add_option("--species", o->species, "Only this species (default: every species, one panel each)");
  cmd->add_option("--vmax", o->vmax, "Upper end of the colour scale [1/m] (default: 99th percentile)");
  add_out_option(cmd, o->out);
  cmd->callback([o]() {
    check_out(o->out);
    db::Reader store = open_results_to_read(o->db);
    const StoredRun run = load_done_run(store, o->run, o->db);
    const auto maps = species_maps(run.maps);
    if (maps.empty()) throw InputError({{"--run", o->run, "run has no density maps"}});
    if (o->species >= static_cast<int>(maps.size()) || o->species < -1)
      throw InputError({{"--species", std::to_string(o->species), "run has species 0 to " + std::to_string(maps.size() - 1)}});
    plot::SpacetimeFigure f;
    f.vmax = o->vmax;
    f.title = "run " + o->run + ": space-time density";
    f.subtitle = scene_text(run.scene);
    auto it = run.scalars.find("wave_speed");
    if (it != run.scalars.end() && std::isfinite(it->second)) {
      char buf[160];
      const auto reg = analysis::regime_from_code(run.scalars.count("regime") ? run.scalars.at("regime") : kNaN);
      std::snprintf(buf, sizeof buf, "; wave speed %+.3g m/s (+ = with the flow), coherence %.2f, regime %s", it->second,
                    run.scalars.count("wave_coherence") ? run.scalars.at("wave_coherence") : kNaN,
                    reg ? analysis::regime_name(*reg) : "?");
      f.subtitle += buf;
    }
    for (int s = 0; s < static_cast<int>(maps.size()); ++s) {
      if (o->species >= 0 && s != o->species) continue;
      char buf[96];
      std::snprintf(buf, sizeof buf, "species %d (d = %g mm)", s, 1e3 * run.scene.species[static_cast<std::size_t>(s)].diameter);
      f.panels.push_back({buf, maps[static_cast<std::size_t>(s)]});
    }
    plot::render_spacetime(o->out, f);
    std::printf("wrote %s (%zu panels)\n", o->out.c_str(), f.panels.size());
  });
}

void add_vfd_plot_command(CLI::App* plot) {
  auto o = std::make_shared<PhaseOptions>();
  auto run = std::make_shared<std::string>();
  auto* cmd = plot->add_subcommand("vfd",
                                   "Segregation: VFD(t) and Lacey M(t) of one run (--run), or the time-averaged VFD "
                                   "over two grid axes of a campaign (--x, --y)");
  add_db_option(cmd, o->db);
  cmd->add_option("--run", *run, "Run id: VFD and Lacey index over time");
  add_campaign_option(cmd, o->campaign);
  cmd->add_option("--x", o->x, "Grid axis along x (campaign mode)");
  cmd->add_option("--y", o->y, "Grid axis along y (campaign mode)");
  add_facet_where_options(cmd, o->facet, o->where);
  cmd->add_flag("--contours", o->contours, "Draw contour lines");
  cmd->add_flag("--no-values", o->no_values, "Do not print the value in each cell");
  cmd->add_option("--range", o->range, "Colour range LO:HI (campaign mode; default: the data's lowest to highest value)");
  add_out_option(cmd, o->out);
  cmd->callback([o, run]() {
    if (run->empty()) {
      if (o->x.empty()) throw InputError({{"--x", "", "give --run ID, or --x and --y for a campaign's VFD diagram"}});
      o->no_arrows = true;
      plot_phase(*o, "vfd", "volume fraction difference VFD (0 mixed, 1 separated)");
      return;
    }
    check_out(o->out);
    db::Reader store = open_results_to_read(o->db);
    const StoredRun r = load_done_run(store, *run, o->db);
    const auto maps = species_maps(r.maps);
    if (maps.size() != 2)
      throw InputError({{"--run", *run, "VFD needs exactly two species; the run has " + std::to_string(maps.size())}});
    const auto s = analysis::segregation_series(maps[0], maps[1], r.scene.pipe_diameter(), r.scene.time.transient);
    char buf[160];
    std::snprintf(buf, sizeof buf, "; cells of %.3g mm (%d), window mean VFD %.3f, Lacey %.3f", 1e3 * s.cell_width, s.cells,
                  s.vfd_mean, s.lacey_mean);
    plot::render_segregation_time(o->out, "run " + *run + ": segregation", scene_text(r.scene) + buf, s);
    std::printf("wrote %s\n", o->out.c_str());
  });
}

}  // namespace

void add_plot_commands(CLI::App& app) {
  auto* plot = app.add_subcommand("plot", "Figures (PNG, SVG or PDF) from a results database: phase, fundamental, spacetime, vfd");
  plot->require_subcommand(1);
  add_phase_plot_command(plot);
  add_fundamental_plot_command(plot);
  add_spacetime_plot_command(plot);
  add_vfd_plot_command(plot);
}

}  // namespace pipeflow
