#include "cli/plot_figures.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>

#include "analysis/plot/lines.hpp"
#include "analysis/regime.hpp"
#include "engine/scene_error.hpp"
#include "sweep/replicate_table.hpp"

#include <sstream>

namespace pipeflow {
namespace {

std::size_t index_of(const std::vector<std::string>& v, const std::string& x) {
  return static_cast<std::size_t>(std::find(v.begin(), v.end(), x) - v.begin());
}

/// Whether a row's run is marked missed (replicates: its seed-to-seed error stayed above target).
bool missed_target(const CampaignData& c, std::size_t r) { return cell_number(c, r, kSeedTargetMet) == 0; }

/// The mark and wave direction of a done row, as the grid cells and the points show them.
void mark_of(const CampaignData& c, std::size_t r, double v, bool arrows, plot::CellMark& mark, int& direction) {
  const auto reg = analysis::regime_from_code(cell_number(c, r, "regime"));
  const std::string id = std::get<std::string>(c.table.rows[r][0]);
  const auto stop = c.stop_reason.find(id);
  const bool jammed = (reg && *reg == analysis::Regime::Jammed) || (stop != c.stop_reason.end() && stop->second == "jammed");
  mark = jammed ? plot::CellMark::Jammed : std::isfinite(v) ? plot::CellMark::None : plot::CellMark::Missing;
  const double w = cell_number(c, r, "wave_speed");
  direction = arrows && reg && *reg == analysis::Regime::DensityWaves && std::isfinite(w) && w != 0 ? (w > 0 ? 1 : -1) : 0;
}

/// Whether the selection, facet by facet, has a row at every combination of the x and y levels.
bool is_full_grid(const CampaignData& c, const Selection& s, const std::string& x, const std::string& y,
                  const std::string& facet) {
  std::map<std::string, std::set<std::pair<std::string, std::string>>> seen;
  for (auto r : s.rows) seen[facet.empty() ? "" : run_label(c, r, facet)].insert({run_label(c, r, x), run_label(c, r, y)});
  for (const auto& [f, pairs] : seen)
    if (pairs.size() != s.levels.at(x).size() * s.levels.at(y).size()) return false;
  return true;
}

bool is_numeric_axis(const CampaignData& c, const Selection& s, const std::string& axis) {
  return std::all_of(s.rows.begin(), s.rows.end(), [&](std::size_t r) { return std::isfinite(cell_number(c, r, axis)); });
}

/// The boundary result of nearest-point cells: --boundary, else the refine block's `by` (and its
/// threshold, default 0.1), else none.
struct Boundary {
  std::string by;
  double threshold = 0.1;
};

Boundary boundary_of(const CampaignData& c, const std::string& option) {
  Boundary b;
  if (option == "none") return b;
  if (c.spec.is_object() && c.spec.contains("refine") && c.spec["refine"].is_object()) {
    const Json& r = c.spec["refine"];
    if (r.contains("threshold") && r["threshold"].is_number()) b.threshold = r["threshold"].get<double>();
    if (option.empty() && r.contains("by") && r["by"].is_string()) b.by = r["by"].get<std::string>();
  }
  if (!option.empty()) {
    b.by = option;
    if (b.by == "regime_name") require_metric(c, "regime", "--boundary");
    else require_metric(c, b.by, "--boundary");
  }
  if (b.by == "regime_name" && c.column("regime") < 0) b.by.clear();  // nothing analysed yet
  return b;
}

/// A heat map of `metric` over x, y, faceted by `facet` ("" = one facet): equal grid cells, or
/// with `points` the runs as points of nearest-point cells.
plot::PhaseFigure phase_figure(const CampaignData& c, const Selection& s, const std::string& x, const std::string& y,
                               const std::string& facet, const std::string& metric, bool arrows, bool points,
                               const Boundary& boundary) {
  plot::PhaseFigure f;
  f.xlabel = axis_title(x);
  f.ylabel = axis_title(y);
  f.metric_label = metric_title(metric);
  if (metric == "regime") {  // a category: named swatches, not a scale with ticks at 1.5 and 2.5
    f.metric_label = "flow regime";
    for (int code = 0; const auto r = analysis::regime_from_code(code); ++code) {
      std::string name = analysis::regime_name(*r);
      std::replace(name.begin(), name.end(), '_', ' ');
      f.categories.push_back(name);
    }
  }
  const std::vector<std::string> facets = facet.empty() ? std::vector<std::string>{""} : s.levels.at(facet);
  const auto& xl = s.levels.at(x);
  const auto& yl = s.levels.at(y);
  const bool any_missed = c.column(kSeedTargetMet) >= 0;
  for (const auto& fv : facets) {
    plot::PhaseFacet p;
    p.title = facet.empty() ? "" : axis_words(facet) + " = " + fv;
    p.xlevels = xl;
    p.ylevels = yl;
    const std::size_t n = xl.size() * yl.size();
    p.values.assign(n, kNaN);
    p.marks.assign(n, plot::CellMark::Missing);
    p.direction.assign(n, 0);
    if (any_missed) p.missed.assign(n, false);
    for (auto r : s.rows) {
      if (!facet.empty() && run_label(c, r, facet) != fv) continue;
      if (points) {
        plot::PhasePoint q;
        q.x = cell_number(c, r, x);
        q.y = cell_number(c, r, y);
        q.value = is_done(c, r) ? cell_number(c, r, metric) : kNaN;
        q.mark = plot::CellMark::Missing;
        if (is_done(c, r)) mark_of(c, r, q.value, arrows, q.mark, q.direction);
        q.missed_target = is_done(c, r) && missed_target(c, r);
        if (boundary.by == "regime_name") {
          const auto reg = analysis::regime_from_code(cell_number(c, r, "regime"));
          if (is_done(c, r) && reg) q.category = analysis::regime_name(*reg);
        } else if (!boundary.by.empty()) {
          q.level = is_done(c, r) ? cell_number(c, r, boundary.by) : kNaN;
        }
        p.points.push_back(q);
        continue;
      }
      const std::size_t k = index_of(yl, run_label(c, r, y)) * xl.size() + index_of(xl, run_label(c, r, x));
      if (!is_done(c, r)) continue;
      const double v = cell_number(c, r, metric);
      p.values[k] = v;
      mark_of(c, r, v, arrows, p.marks[k], p.direction[k]);
      if (any_missed) p.missed[k] = missed_target(c, r);
    }
    // (A facet without runs keeps its grid of missing cells: the points of nothing cannot be drawn.)
    if (points && !p.points.empty()) p.values.clear();
    f.facets.push_back(std::move(p));
  }
  double lo = 0, hi = 0;
  std::vector<double> all;
  for (const auto& p : f.facets) {
    all.insert(all.end(), p.values.begin(), p.values.end());
    for (const auto& q : p.points) all.push_back(q.value);
  }
  plot::finite_range(all, lo, hi);
  if (lo < 0 && hi > 0) {  // signed metric: diverging colours, symmetric about 0
    f.colormap = plot::Colormap::Diverging;
    f.fixed_range = true;
    f.hi = std::max(-lo, hi);
    f.lo = -f.hi;
  }
  if (points && !boundary.by.empty()) {
    if (boundary.by == "regime_name") {
      f.boundary_label = "the regime changes";
    } else {  // numeric: a change of more than the threshold times the result's range
      double blo = INFINITY, bhi = -INFINITY;
      for (const auto& p : f.facets)
        for (const auto& q : p.points)
          if (std::isfinite(q.level)) blo = std::min(blo, q.level), bhi = std::max(bhi, q.level);
      if (bhi > blo) {
        f.boundary_step = boundary.threshold * (bhi - blo);
        char buf[160];
        std::snprintf(buf, sizeof buf, "%s changes by more than %g of its range", boundary.by.c_str(), boundary.threshold);
        f.boundary_label = buf;
      }
    }
  }
  return f;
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

}  // namespace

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

void require_metric(const CampaignData& c, const std::string& metric, const char* option) {
  if (c.column(metric) >= 0 && c.column(metric) > c.column("state")) return;
  std::string known;
  for (const auto& m : c.metrics()) known += (known.empty() ? "" : ", ") + m;
  throw InputError({{option, metric, "no such result in campaign " + c.name + " (results: " +
                                         (known.empty() ? "none yet: no run is done" : known) + ")"}});
}

namespace {

/// The numbers behind a phase diagram: one line per cell (or per run of nearest-point cells).
std::string phase_csv(const plot::PhaseFigure& f, const std::string& x, const std::string& y, const std::string& metric) {
  std::ostringstream t;
  t.precision(10);
  t << "panel," << csv_cell(x) << ',' << csv_cell(y) << ',' << csv_cell(metric) << '\n';
  for (const auto& p : f.facets) {
    if (!p.points.empty()) {
      for (const auto& q : p.points) t << csv_cell(p.title) << ',' << q.x << ',' << q.y << ',' << q.value << '\n';
      continue;
    }
    for (std::size_t j = 0; j < p.ylevels.size(); ++j)
      for (std::size_t i = 0; i < p.xlevels.size(); ++i)
        t << csv_cell(p.title) << ',' << csv_cell(p.xlevels[i]) << ',' << csv_cell(p.ylevels[j]) << ','
          << p.values[j * p.xlevels.size() + i] << '\n';
  }
  return t.str();
}

}  // namespace

std::string write_phase(const db::Reader& store, const PhaseOptions& o, const std::string& metric, const std::string& what,
                        const plot::Target& to) {
  if (o.y.empty()) throw InputError({{"--y", "", "a phase diagram needs a second grid axis (--y)"}});
  if (o.cells != "auto" && o.cells != "grid" && o.cells != "voronoi")
    throw InputError({{"--cells", o.cells, "expected auto, grid or voronoi"}});
  const CampaignData c = load_campaign_data(store, o.campaign, o.db);
  require_metric(c, metric);
  std::vector<std::pair<std::string, std::string>> used = {{"--x", o.x}, {"--y", o.y}};
  if (!o.facet.empty()) used.push_back({"--facet", o.facet});
  const Selection s = select_runs(c, used, o.where);
  const bool numeric = is_numeric_axis(c, s, o.x) && is_numeric_axis(c, s, o.y);
  if (o.cells == "voronoi" && !numeric)
    throw InputError({{"--cells", o.cells, "nearest-point cells need numeric --x and --y axes (" + o.x + ", " + o.y + ")"}});
  const bool points = o.cells == "voronoi" || (o.cells == "auto" && numeric && !is_full_grid(c, s, o.x, o.y, o.facet));
  const Boundary boundary = points ? boundary_of(c, o.boundary) : Boundary{};
  plot::PhaseFigure f = phase_figure(c, s, o.x, o.y, o.facet, metric, !o.no_arrows, points, boundary);
  f.contours = o.contours && !points;
  f.annotate = !o.no_values;
  apply_range(f, o.range);
  f.title = "campaign " + c.name + ": " + what;
  f.subtitle = fixed_text(c, s, {o.x, o.y, o.facet});
  plot::render_phase(to, f);
  if (!o.csv.empty()) write_output_file("--csv", o.csv, phase_csv(f, o.x, o.y, metric));
  char buf[512];
  std::snprintf(buf, sizeof buf, "wrote %s (%s over %s x %s, %zu runs%s)", o.out.c_str(), metric.c_str(), o.x.c_str(),
                o.y.c_str(), s.rows.size(), points ? ", nearest-point cells" : "");
  return buf;
}

std::string write_fundamental(const db::Reader& store, const FundamentalOptions& o, const plot::Target& to) {
  const CampaignData c = load_campaign_data(store, o.campaign, o.db);
  require_metric(c, o.metric);
  std::string group = o.group;
  if (group.empty() && std::find(c.axes.begin(), c.axes.end(), "pipe.aspect_ratio") != c.axes.end() &&
      o.x != "pipe.aspect_ratio" && o.facet != "pipe.aspect_ratio")
    group = "pipe.aspect_ratio";
  std::vector<std::pair<std::string, std::string>> used = {{"--x", o.x}};
  if (!group.empty()) used.push_back({"--group", group});
  if (!o.facet.empty()) used.push_back({"--facet", o.facet});
  const Selection s = select_runs(c, used, o.where);
  const FundamentalTable t = fundamental_table(c, s, o.x, group, o.facet, o.metric);
  std::vector<std::string> varying = {o.x, group, o.facet};
  plot::render_fundamental(to, "campaign " + c.name + ": fundamental diagram " + o.metric + "(" + o.x + ")",
                           fixed_text(c, s, varying) + (fixed_text(c, s, varying).empty() ? "" : "; ") +
                               "filled circles: measured wave speed of runs in the density_waves regime",
                           t.facets);
  if (!o.csv.empty()) write_output_file("--csv", o.csv, t.csv);
  return t.csv;
}

}  // namespace pipeflow
