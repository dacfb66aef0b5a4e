// `pipeflow report --db F [--campaign C] --out report.html`: one self-contained HTML file of a
// campaign - its spec and status, its phase diagrams and fundamental diagram (the figures of
// `pipeflow plot`, as PNG data URIs), the runs with the largest relative error or not converged,
// the points whose replicates missed their target, and the failed runs with their error text
// (docs/analysis.md "Report"). No scripts, styles or images from the network.
#include <openssl/evp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <sstream>

#include "analysis/convergence.hpp"
#include "analysis/regime.hpp"
#include "cli/commands.hpp"
#include "cli/common.hpp"
#include "cli/plot_data.hpp"
#include "cli/plot_figures.hpp"
#include "engine/scene_error.hpp"
#include "sweep/refine_runs.hpp"  // kRefineRoundAxis
#include "sweep/replicate_spec.hpp"
#include "sweep/replicate_table.hpp"

namespace pipeflow {
namespace {

/// Rows of the "largest relative error" table.
constexpr std::size_t kWorstRuns = 10;

std::string html(const std::string& s) {
  std::string o;
  for (char ch : s) {
    switch (ch) {
      case '&': o += "&amp;"; break;
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '"': o += "&quot;"; break;
      default: o += ch;
    }
  }
  return o;
}

std::string base64(const std::string& bytes) {
  std::string out(4 * ((bytes.size() + 2) / 3) + 1, '\0');
  const int n = EVP_EncodeBlock(reinterpret_cast<unsigned char*>(out.data()),
                                reinterpret_cast<const unsigned char*>(bytes.data()), static_cast<int>(bytes.size()));
  out.resize(static_cast<std::size_t>(n));
  return out;
}

std::string number(double v) {
  if (!std::isfinite(v)) return "";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

/// The report's sections, appended in order.
class Report {
 public:
  void heading(const std::string& text) { body_ << "<h2>" << html(text) << "</h2>\n"; }
  void paragraph(const std::string& text) { body_ << "<p>" << html(text) << "</p>\n"; }
  void pre(const std::string& text) { body_ << "<pre>" << html(text) << "</pre>\n"; }
  /// Folded text (open by a click; no script).
  void details(const std::string& summary, const std::string& text) {
    body_ << "<details><summary>" << html(summary) << "</summary><pre>" << html(text) << "</pre></details>\n";
  }
  /// A PNG (its bytes) as a data URI, with its caption.
  void figure(const std::string& png, const std::string& caption) {
    body_ << "<figure><img alt=\"" << html(caption) << "\" src=\"data:image/png;base64," << base64(png)
          << "\"><figcaption>" << html(caption) << "</figcaption></figure>\n";
  }
  void table(const std::vector<std::string>& head, const std::vector<std::vector<std::string>>& rows) {
    body_ << "<table><thead><tr>";
    for (const auto& h : head) body_ << "<th>" << html(h) << "</th>";
    body_ << "</tr></thead><tbody>\n";
    for (const auto& r : rows) {
      body_ << "<tr>";
      for (const auto& c : r) body_ << "<td>" << html(c) << "</td>";
      body_ << "</tr>\n";
    }
    body_ << "</tbody></table>\n";
  }
  std::string document(const std::string& title) const {
    return "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>" + html(title) +
           "</title>\n<style>body{font-family:sans-serif;max-width:1150px;margin:2em auto;padding:0 1em;color:#222}"
           "table{border-collapse:collapse;font-size:0.85em;margin:0.5em 0}th,td{border:1px solid #bbb;padding:2px 6px;"
           "text-align:left}th{background:#eee}pre{background:#f6f6f6;padding:0.6em;overflow-x:auto;font-size:0.8em}"
           "img{max-width:100%;border:1px solid #ddd}figure{margin:1em 0}figcaption{font-size:0.85em;color:#555}"
           "</style></head><body>\n<h1>" + html(title) + "</h1>\n" + body_.str() + "</body></html>\n";
  }

 private:
  std::ostringstream body_;
};

/// The axes of the figures: x, y and facet among the axes with more than one value (the refine
/// axes when refined; else volume_fraction first), the others fixed at their first value.
struct FigureAxes {
  std::vector<std::string> varying;  ///< axes with more than one value
  std::string x, y, facet;
  std::vector<std::string> where;    ///< PATH=VALUE for the other varying axes
};

FigureAxes figure_axes(const CampaignData& c) {
  std::vector<std::pair<std::string, std::string>> all;
  for (const auto& a : c.axes) all.push_back({"axis", a});
  const Selection s = select_runs(c, all, {});
  FigureAxes f;
  for (const auto& a : c.axes)
    if (a != kRefineRoundAxis && s.levels.at(a).size() > 1) f.varying.push_back(a);
  std::vector<std::string> order = f.varying;
  if (c.spec.contains("refine") && c.spec["refine"].contains("axes")) {
    std::vector<std::string> first;
    for (const auto& a : c.spec["refine"]["axes"]) first.push_back(a.get<std::string>());
    for (const auto& a : f.varying)
      if (std::find(first.begin(), first.end(), a) == first.end()) first.push_back(a);
    order = first;
  } else {
    const auto vf = std::find(order.begin(), order.end(), "volume_fraction");
    if (vf != order.end()) std::rotate(order.begin(), vf, vf + 1);
  }
  if (order.size() > 0) f.x = order[0];
  if (order.size() > 1) f.y = order[1];
  if (order.size() > 2) f.facet = order[2];
  for (std::size_t k = 3; k < order.size(); ++k) f.where.push_back(order[k] + "=" + s.levels.at(order[k]).front());
  return f;
}

std::string joined(const std::vector<std::string>& v, const std::string& sep = ", ") {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : sep) + x;
  return s;
}

void add_figures(Report& rep, const db::Reader& store, const std::string& db_path, const CampaignData& c) {
  const FigureAxes ax = figure_axes(c);
  rep.heading("Phase diagrams");
  const std::string fixed = ax.where.empty() ? "" : " (fixed: " + joined(ax.where) + ")";
  std::vector<std::string> metrics;
  for (const char* m : {"mass_flux_mean", "regime"})
    if (c.column(m) > c.column("state")) metrics.push_back(m);
  if (c.column(std::string("mass_flux_mean_seed_stderr_rel")) > c.column("state")) metrics.push_back("mass_flux_mean_seed_stderr_rel");
  if (ax.y.empty() || metrics.empty()) {
    rep.paragraph(ax.y.empty() ? "No phase diagram: fewer than two grid axes vary (" + joined(ax.varying) + ")."
                               : "No phase diagram: no run has a result yet.");
  }
  for (const auto& m : ax.y.empty() ? std::vector<std::string>{} : metrics) {
    PhaseOptions o;
    o.db = db_path;
    o.campaign = c.name;
    o.x = ax.x;
    o.y = ax.y;
    o.facet = ax.facet;
    o.where = ax.where;
    try {
      std::string png;
      write_phase(store, o, m, phase_what(m, o.x, o.y), plot::Target::png_bytes(png));
      rep.figure(png, m + " over " + o.x + " x " + o.y + (o.facet.empty() ? "" : ", one panel per " + o.facet) + fixed);
    } catch (const InputError& e) {
      rep.paragraph("No phase diagram of " + m + ": " + (e.issues().empty() ? e.what() : e.issues()[0].text()));
    }
  }
  rep.heading("Fundamental diagram");
  if (std::find(ax.varying.begin(), ax.varying.end(), "volume_fraction") == ax.varying.end() ||
      c.column("mass_flux_mean") <= c.column("state")) {
    rep.paragraph("No fundamental diagram: volume_fraction does not vary, or no run has a flux yet.");
    return;
  }
  FundamentalOptions o;
  o.db = db_path;
  o.campaign = c.name;
  o.x = "volume_fraction";
  // One line per value of the next axis, one panel per value of the one after; the rest fixed.
  std::vector<std::string> rest;
  for (const auto& a : ax.varying)
    if (a != "volume_fraction") rest.push_back(a);
  const Selection all = [&] {
    std::vector<std::pair<std::string, std::string>> used;
    for (const auto& a : c.axes) used.push_back({"axis", a});
    return select_runs(c, used, {});
  }();
  if (!rest.empty()) o.group = rest[0];
  if (rest.size() > 1) o.facet = rest[1];
  for (std::size_t i = 2; i < rest.size(); ++i) o.where.push_back(rest[i] + "=" + all.levels.at(rest[i]).front());
  try {
    std::string png;
    write_fundamental(store, o, plot::Target::png_bytes(png));
    rep.figure(png, "mass flux over volume fraction" + (o.group.empty() ? "" : ", one line per " + o.group) +
                          (o.facet.empty() ? "" : ", one panel per " + o.facet) +
                          (o.where.empty() ? "" : " (fixed: " + joined(o.where) + ")"));
  } catch (const InputError& e) {
    rep.paragraph(std::string("No fundamental diagram: ") + (e.issues().empty() ? e.what() : e.issues()[0].text()));
  }
}

/// The per-run tables: the largest relative errors, the runs not converged, the failed runs.
void add_run_tables(Report& rep, const db::Reader& store, const std::string& campaign) {
  const db::Table t = store.campaign_table(campaign);
  const auto axes = store.campaign_axes(campaign);
  auto col = [&](const std::string& n) {
    const auto it = std::find(t.columns.begin(), t.columns.end(), n);
    return it == t.columns.end() ? -1 : static_cast<int>(it - t.columns.begin());
  };
  auto num = [&](const std::vector<db::Value>& row, const std::string& n) {
    const int k = col(n);
    return k < 0 ? NAN : value_number(row[static_cast<std::size_t>(k)]);
  };
  std::map<std::string, std::string> stop;
  for (const auto& r : store.runs(campaign)) stop[r.run_id] = r.stop_reason;
  std::vector<std::string> head = {"run"};
  head.insert(head.end(), axes.begin(), axes.end());
  for (const char* h : {"mass_flux_mean [kg/s]", "mass_flux_stderr [kg/s]", "relative error", "flux_trend_relative",
                        "regime", "stopped"})
    head.push_back(h);
  struct Row {
    double rel;
    std::vector<std::string> cells;
    bool unconverged;
  };
  std::vector<Row> rows;
  for (const auto& row : t.rows) {
    if (std::get<std::string>(row[static_cast<std::size_t>(col("state"))]) != db::kDone) continue;
    const std::string id = std::get<std::string>(row[0]);
    const double q = num(row, "mass_flux_mean"), e = num(row, "mass_flux_stderr"), trend = num(row, "flux_trend_relative");
    const double rel = analysis::relative_error(q, e);
    const auto reg = analysis::regime_from_code(num(row, "regime"));
    Row r{rel, {id}, analysis::flux_unsettled(reg, trend)};
    for (const auto& a : axes) r.cells.push_back(value_label(row[static_cast<std::size_t>(col(a))]));
    for (double v : {q, e, rel, trend}) r.cells.push_back(number(v));
    r.cells.push_back(reg ? analysis::regime_name(*reg) : "");
    r.cells.push_back(stop[id]);
    rows.push_back(std::move(r));
  }
  std::vector<Row> worst = rows;
  std::stable_sort(worst.begin(), worst.end(), [](const Row& a, const Row& b) {
    const double x = std::isfinite(a.rel) ? a.rel : -1, y = std::isfinite(b.rel) ? b.rel : -1;
    return x > y;
  });
  if (worst.size() > kWorstRuns) worst.resize(kWorstRuns);
  std::vector<std::vector<std::string>> cells;
  rep.heading("Runs with the largest relative error");
  rep.paragraph("The batch-means standard error of the mean flux over |mean flux|, largest first (" +
                std::to_string(worst.size()) + " of " + std::to_string(rows.size()) + " done runs).");
  for (const auto& r : worst) cells.push_back(r.cells);
  rep.table(head, cells);
  cells.clear();
  for (const auto& r : rows)
    if (r.unconverged) cells.push_back(r.cells);
  rep.heading("Runs not converged");
  char buf[200];
  std::snprintf(buf, sizeof buf,
                "Done runs whose flux still changes: regime free_fall (the bulk still accelerates), or |flux_trend_relative| > %g "
                "(the flux changed by more than %g %% of its mean over the averaging window): %zu.",
                analysis::kFluxTrendLimit, 100 * analysis::kFluxTrendLimit, cells.size());
  rep.paragraph(buf);
  if (!cells.empty()) rep.table(head, cells);

  const auto failed = store.runs(campaign, db::kFailed);
  rep.heading("Failed runs");
  if (failed.empty()) {
    rep.paragraph("None.");
    return;
  }
  cells.clear();
  for (const auto& r : failed) cells.push_back({r.run_id, std::to_string(r.attempts), r.error});
  rep.table({"run", "attempts", "diagnosis (error)"}, cells);
}

/// Replicates: the points that missed their target.
void add_replicates(Report& rep, const CampaignData& c) {
  const auto reps = replicates_of(c.spec);
  if (!reps || c.column(kSeedTargetMet) < 0) return;
  rep.heading("Replicates");
  std::vector<std::vector<std::string>> cells;
  const std::string rel = reps->result + "_seed_stderr_rel";
  std::size_t met = 0;
  for (std::size_t r = 0; r < c.table.rows.size(); ++r) {
    if (cell_number(c, r, kSeedTargetMet) == 1) {
      ++met;
      continue;
    }
    std::vector<std::string> row;
    for (const auto& a : c.axes) row.push_back(run_label(c, r, a));
    for (const auto* n : {kSeedRuns, kSeedCount}) row.push_back(number(cell_number(c, r, n)));
    row.push_back(number(cell_number(c, r, reps->result)));
    row.push_back(number(cell_number(c, r, rel)));
    cells.push_back(std::move(row));
  }
  char buf[240];
  std::snprintf(buf, sizeof buf, "%zu of %zu points met the target (seed-to-seed standard error of %s <= %g of |mean|, %zu to %zu seeds); "
                "the others (dashed outline in the phase diagrams):", met, c.table.rows.size(), reps->result.c_str(),
                reps->rule.stderr_rel, reps->rule.min, reps->rule.max);
  rep.paragraph(buf);
  std::vector<std::string> head = c.axes;
  for (const std::string& h : {std::string("seed runs"), std::string("seeds with result"), reps->result + " (mean)", rel})
    head.push_back(h);
  if (!cells.empty()) rep.table(head, cells);
}

void write_report(const std::string& db_path, const std::string& campaign, const std::string& out) {
  if (out.size() < 5 || (out.substr(out.size() - 5) != ".html" && out.substr(out.size() - 4) != ".htm"))
    throw InputError({{"--out", out, "a report is an HTML file: name it *.html"}});
  const auto parent = std::filesystem::path(out).parent_path();
  if (!parent.empty() && !std::filesystem::is_directory(parent))
    throw InputError({{"--out", out, "folder " + parent.string() + " does not exist"}});
  db::Reader store = open_results_to_read(db_path);
  const CampaignData c = load_campaign_data(store, campaign, db_path);
  Report rep;
  std::time_t now = std::time(nullptr);
  char when[64];
  std::strftime(when, sizeof when, "%Y-%m-%d %H:%M UTC", std::gmtime(&now));
  rep.paragraph("Results file " + db_path + ", written " + when + " by pipeflow " PIPEFLOW_VERSION ".");

  rep.heading("Status");
  for (const auto& s : store.counts()) {
    if (s.campaign != c.name) continue;
    rep.table({"pending", "running", "done", "failed"},
              {{std::to_string(s.pending), std::to_string(s.running), std::to_string(s.done), std::to_string(s.failed)}});
  }
  if (std::find(c.axes.begin(), c.axes.end(), kRefineRoundAxis) != c.axes.end()) {
    std::map<std::string, std::pair<int, int>> per_round;
    for (std::size_t r = 0; r < c.table.rows.size(); ++r) {
      auto& n = per_round[run_label(c, r, kRefineRoundAxis)];
      ++n.first;
      n.second += is_done(c, r) ? 1 : 0;
    }
    std::vector<std::vector<std::string>> cells;
    for (const auto& [round, n] : per_round) cells.push_back({round, std::to_string(n.first), std::to_string(n.second)});
    rep.paragraph("Points per round of refinement" + std::string(replicates_of(c.spec) ? " (each with its seeds)" : "") + ":");
    rep.table({"refine_round", "points", "done"}, cells);
  }
  rep.heading("Spec");
  rep.details("the campaign's spec as registered (JSON; click to open)", c.spec.dump(2));

  add_figures(rep, store, db_path, c);
  add_replicates(rep, c);
  add_run_tables(rep, store, c.name);

  write_output_file("--out", out, rep.document("pipeflow report: campaign " + c.name));
}

}  // namespace

void add_report_command(CLI::App& app) {
  struct O { std::string db, campaign, out; };
  auto o = std::make_shared<O>();
  auto* cmd = app.add_subcommand(
      "report",
      "Write one self-contained HTML file of a campaign: its spec and status, its phase diagrams and fundamental "
      "diagram (embedded PNG), the runs with the largest relative error or not converged, the points whose "
      "replicates missed their target, and the failed runs with their error text. Opens offline in any browser");
  cmd->add_option("--db", o->db, "Results database")->required();
  cmd->add_option("--campaign", o->campaign, "Campaign (default: the only one)");
  cmd->add_option("--out", o->out, "Output file (.html)")->required();
  cmd->callback([o]() {
    write_report(o->db, o->campaign, o->out);
    std::printf("wrote %s (%ju bytes)\n", o->out.c_str(), static_cast<std::uintmax_t>(std::filesystem::file_size(o->out)));
  });
}

}  // namespace pipeflow
