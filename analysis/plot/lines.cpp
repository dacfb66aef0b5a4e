#include "analysis/plot/lines.hpp"

#include <cmath>

#include "analysis/plot/figure.hpp"

namespace pipeflow::plot {

namespace {
// Panel sizes [pt]: the fundamental diagram's grid of panels (q above, wave speeds below, one
// column per facet); segregation over time as two stacked panels, wide along the time axis.
constexpr double kFundamentalW = 440, kFundamentalH = 300;
constexpr double kSegregationW = 640, kSegregationH = 260;
}  // namespace

void render_fundamental(const Target& to, const std::string& title, const std::string& subtitle,
                        const std::vector<FundamentalFacet>& facets) {
  std::vector<Panel> top, bottom;
  for (const auto& f : facets) {
    Panel q{f.title, "volume fraction phi [-]", "mass flux q [kg/s]", {}, true};
    Panel c{f.title.empty() ? "" : f.title + ": wave speed", "volume fraction phi [-]",
            "wave speed [m/s], + = with the flow", {}, true};
    int k = 0;
    for (const auto& line : f.lines) {
      Series s{line.label, {}, {}, line.q_err, category_colour(k), true, false, Marker::FilledCircle};
      Series pred{k == 0 ? "dq/dlambda (kinematic)" : "", {}, {}, {}, category_colour(k), true, true, Marker::OpenTriangle};
      Series meas{k == 0 ? "measured, density_waves regime" : "", {}, {}, {}, category_colour(k), false, false, Marker::FilledCircle};
      Series pattern{k == 0 ? "measured, other regimes" : "", {}, {}, {}, category_colour(k), false, false, Marker::OpenCircle};
      for (std::size_t i = 0; i < line.rows.size(); ++i) {
        s.x.push_back(line.rows[i].phi);
        s.y.push_back(line.rows[i].q);
        pred.x.push_back(line.rows[i].phi);
        pred.y.push_back(line.rows[i].c_kin);
        const double w = i < line.wave_speed.size() ? line.wave_speed[i] : NAN;
        const bool waves = i < line.waves.size() && line.waves[i];
        (waves ? meas : pattern).x.push_back(line.rows[i].phi);
        (waves ? meas : pattern).y.push_back(w);
      }
      q.series.push_back(std::move(s));
      c.series.push_back(std::move(pred));
      c.series.push_back(std::move(meas));
      c.series.push_back(std::move(pattern));
      ++k;
    }
    top.push_back(std::move(q));
    bottom.push_back(std::move(c));
  }
  std::vector<Panel> all = top;
  all.insert(all.end(), bottom.begin(), bottom.end());
  render_panels(to, title, subtitle, all, static_cast<int>(facets.size()), kFundamentalW, kFundamentalH);
}

void render_segregation_time(const Target& to, const std::string& title, const std::string& subtitle,
                             const analysis::SegregationSeries& s) {
  Panel v{"volume fraction difference", "time t [s]", "VFD [-]", {}, false, true, 0, 1};
  v.series.push_back(Series{"VFD", s.time, s.vfd, {}, category_colour(0), true, false, Marker::None});
  v.series.push_back(Series{"random-mixing floor", s.time, s.vfd_random, {}, category_colour(1), true, true, Marker::None});
  Panel l{"Lacey mixing index", "time t [s]", "M [-] (1 mixed, 0 segregated)", {}, true};
  l.series.push_back(Series{"M", s.time, s.lacey, {}, category_colour(2), true, false, Marker::None});
  render_panels(to, title, subtitle, {v, l}, 1, kSegregationW, kSegregationH);
}

}  // namespace pipeflow::plot
