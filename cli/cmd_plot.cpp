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
#include "cli/plot_figures.hpp"
#include "sweep/derived_results.hpp"

namespace pipeflow {

namespace {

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

void add_cells_options(CLI::App* cmd, PhaseOptions& o) {
  cmd->add_option("--cells", o.cells,
                  "auto (default): nearest-point (Voronoi) cells when the runs are not a full grid of two numeric "
                  "axes (a refined campaign), else equal grid cells; grid; voronoi");
  cmd->add_option("--boundary", o.boundary,
                  "With nearest-point cells: the result whose change the boundary line marks (regime_name or a numeric "
                  "result; default: the refine block's \"by\"; none: no line)");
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
  add_cells_options(cmd, o);
  cmd->add_option("--csv", o.csv, "Also write the numbers behind the figure: panel,x,y,value");
  add_out_option(cmd, o.out);
}

void plot_phase(const PhaseOptions& o, const std::string& metric, const std::string& what) {
  check_out(o.out);
  db::Reader store = open_results_to_read(o.db);
  std::printf("%s\n", write_phase(store, o, metric, what, o.out).c_str());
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
  cmd->callback([o]() { plot_phase(*o, o->metric, phase_what(o->metric, o->x, o->y)); });
}

void add_fundamental_plot_command(CLI::App* plot) {
  auto o = std::make_shared<FundamentalOptions>();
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
    db::Reader store = open_results_to_read(o->db);
    check_out(o->out);
    std::cout << write_fundamental(store, *o, o->out);
    std::fprintf(stderr, "wrote %s\n", o->out.c_str());
  });
}

void add_spacetime_plot_command(CLI::App* plot) {
  struct O { std::string db, run, out, csv; int species = -1; double vmax = 0; };
  auto o = std::make_shared<O>();
  auto* cmd = plot->add_subcommand("spacetime", "Space-time density maps n_s(z, t) of one run (paper Fig. 4)");
  add_db_option(cmd, o->db);
  cmd->add_option("--run", o->run, "Run id")->required();
  cmd->add_option("--species", o->species, "Only this species (default: every species, one panel each)");
  cmd->add_option("--vmax", o->vmax, "Upper end of the colour scale [1/m] (default: 99th percentile)");
  cmd->add_option("--csv", o->csv, "Also write the maps drawn: species,time,z,density (one line per bin and sample)");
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
    if (!o->csv.empty()) {
      std::ostringstream t;
      t.precision(7);  // the maps hold float32 values
      t << "species,time,z,density\n";
      for (int sp = 0; sp < static_cast<int>(maps.size()); ++sp) {
        if (o->species >= 0 && sp != o->species) continue;
        const auto& m = maps[static_cast<std::size_t>(sp)];
        for (int r = 0; r < m.rows; ++r)
          for (int b = 0; b < m.cols; ++b) t << sp << ',' << m.time(r) << ',' << m.z0 + b * m.dz << ',' << m.at(r, b) << '\n';
      }
      write_output_file("--csv", o->csv, t.str());
    }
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
  add_cells_options(cmd, *o);
  cmd->add_option("--csv", o->csv, "Also write the numbers behind the figure (--run: time,vfd,vfd_random,lacey)");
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
    if (!o->csv.empty()) {
      std::ostringstream t;
      t.precision(10);
      t << "time,vfd,vfd_random,lacey\n";
      for (std::size_t k = 0; k < s.time.size(); ++k)
        t << s.time[k] << ',' << s.vfd[k] << ',' << s.vfd_random[k] << ',' << s.lacey[k] << '\n';
      write_output_file("--csv", o->csv, t.str());
    }
    std::printf("wrote %s\n", o->out.c_str());
  });
}

}  // namespace

void add_plot_commands(CLI::App& app) {
  auto* plot = app.add_subcommand(
      "plot", "Figures (PNG, SVG or PDF) from a results database: phase, fundamental, spacetime, vfd, across, radial");
  plot->require_subcommand(1);
  add_phase_plot_command(plot);
  add_fundamental_plot_command(plot);
  add_spacetime_plot_command(plot);
  add_vfd_plot_command(plot);
  add_across_plot_command(plot);  // cmd_plot_search.cpp
  add_radial_plot_command(plot);
}

}  // namespace pipeflow
