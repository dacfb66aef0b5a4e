#include "sweep/refine_runs.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "analysis/regime.hpp"
#include "sweep/scheduler.hpp"

namespace pipeflow {
namespace {

/// The sorted distinct values of a numeric axis (validated by read_refine_block).
std::vector<double> axis_values(const Campaign& c, const std::string& path) {
  std::set<double> s;
  for (const auto& a : c.axes)
    if (a.path == path)
      for (const auto& v : a.values) s.insert(v.get<double>());
  return {s.begin(), s.end()};
}

/// The axis value at lattice coordinate u (scale: lattice steps per base step). Between two base
/// values the lattice is uniform, so a midpoint of a cell is the midpoint of its values.
double lattice_value(const std::vector<double>& values, std::int64_t u, std::int64_t scale) {
  const auto a = static_cast<std::size_t>(u / scale);
  const std::int64_t f = u % scale;
  if (f == 0) return values[a];
  return values[a] + (values[a + 1] - values[a]) * (static_cast<double>(f) / static_cast<double>(scale));
}

std::int64_t index_of(const std::vector<double>& values, double v) {
  return std::lower_bound(values.begin(), values.end(), v) - values.begin();
}

const Json* grid_value(const CampaignRun& r, const std::string& path) {
  for (const auto& [p, v] : r.grid_values)
    if (p == path) return &v;
  return nullptr;
}

/// A base run's slice: the values of every axis except the two refined ones.
std::string slice_key(const CampaignRun& r, const RefineSpec& s) {
  Json key = Json::array();
  for (const auto& [p, v] : r.grid_values)
    if (p != s.x_axis && p != s.y_axis) key.push_back({p, v});
  return key.dump();
}

std::string point_text(const std::vector<std::pair<std::string, Json>>& values) {
  std::string t;
  for (const auto& [p, v] : values) t += (t.empty() ? "" : ", ") + p + "=" + json_brief(v);
  return t;
}

}  // namespace

RefinementPlan plan_refinement(const Campaign& c, const RefineSpec& s, const RefineOutcome& outcome) {
  RefinementPlan plan;
  const std::vector<double> xs = axis_values(c, s.x_axis), ys = axis_values(c, s.y_axis);
  const std::int64_t scale = std::int64_t{1} << s.rounds;

  // The base grid: each run on the lattice of its slice. A slice's representative run lends its
  // other grid values to the points refined in it.
  std::map<std::string, int> slice_of;
  std::vector<const CampaignRun*> representative;
  std::map<refine::LatticePoint, std::string> run_at;  // lattice point -> run id ("" : invalid scene)
  std::vector<refine::LatticePoint> known;
  std::set<std::string> ids;
  for (const auto& r : c.runs) {
    const std::string key = slice_key(r, s);
    auto [it, fresh] = slice_of.emplace(key, static_cast<int>(representative.size()));
    if (fresh) representative.push_back(&r);
    const refine::LatticePoint p{it->second, index_of(xs, grid_value(r, s.x_axis)->get<double>()) * scale,
                                 index_of(ys, grid_value(r, s.y_axis)->get<double>()) * scale};
    if (run_at.emplace(p, r.run_id).second) known.push_back(p);
    ids.insert(r.run_id);
    RefinedRun base{r, 0};
    base.run.grid_values.emplace_back(kRefineRoundAxis, 0);
    plan.runs.push_back(std::move(base));
  }
  std::vector<refine::Cell> leaves;
  for (int g = 0; g < static_cast<int>(representative.size()); ++g) {
    auto cells = refine::base_cells(g, xs.size(), ys.size(), s.rounds);
    leaves.insert(leaves.end(), cells.begin(), cells.end());
  }
  const Json base = c.spec.contains("base") ? c.spec["base"] : Json::object();

  for (int k = 1; k <= s.rounds; ++k) {
    // Round k needs the final outcome of every point before it.
    std::map<refine::LatticePoint, refine::Sample> samples;
    for (const auto& p : known) {
      const std::string& id = run_at[p];
      if (id.empty()) {
        samples[p] = {};
        continue;
      }
      auto o = outcome(id);
      if (!o) return plan;
      samples[p] = *o;
    }
    refine::RuleOptions options;
    options.categorical = s.categorical;
    options.threshold = s.threshold;
    if (!s.categorical) {
      // The result's range over the campaign: every sample known so far.
      double lo = INFINITY, hi = -INFINITY;
      for (const auto& [p, smp] : samples)
        if (smp.present) lo = std::min(lo, smp.number), hi = std::max(hi, smp.number);
      options.range = hi > lo ? hi - lo : 0;
    }
    const auto budget = static_cast<std::size_t>(std::max(0L, s.max_runs - plan.refined_points));
    const refine::Round round =
        refine::next_round(leaves, known, [&](const refine::LatticePoint& p) { return samples.at(p); }, options, budget);
    plan.rounds_planned = k;
    if (round.points.empty()) {
      plan.complete = true;
      return plan;
    }
    for (const auto& p : round.points) {
      known.push_back(p);
      ++plan.refined_points;
      auto values = representative[static_cast<std::size_t>(p.group)]->grid_values;
      for (auto& [path, v] : values) {
        if (path == s.x_axis) v = lattice_value(xs, p.u, scale);
        if (path == s.y_axis) v = lattice_value(ys, p.v, scale);
      }
      Json doc = base;
      for (const auto& [path, v] : values) set_json_path(doc, path, v);
      RefinedRun r;
      r.round = k;
      try {
        r.run.scene = scene_from_json(doc);
      } catch (const InputError& e) {
        // A midpoint can be invalid where both ends are not (e.g. a grain count); it stays
        // without a sample, like an excluded point.
        run_at[p] = "";
        plan.invalid.push_back(point_text(values) + ": " + (e.issues().empty() ? e.what() : e.issues()[0].text()));
        continue;
      }
      r.run.params = scene_to_json(r.run.scene);
      r.run.run_id = run_id(r.run.scene);
      run_at[p] = r.run.run_id;
      r.run.grid_values = values;
      r.run.grid_values.emplace_back(kRefineRoundAxis, k);
      if (ids.insert(r.run.run_id).second) plan.runs.push_back(std::move(r));
    }
    leaves = round.leaves;
  }
  plan.complete = true;
  return plan;
}

RefineOutcome store_outcome(const db::Reader& store, const RefineSpec& s, int max_attempts) {
  return [&store, s, max_attempts](const std::string& id) -> std::optional<refine::Sample> {
    const auto info = store.run(id);
    if (!info || !run_is_final(*info, max_attempts)) return std::nullopt;
    if (info->state == db::kFailed) return refine::Sample{};
    const auto scalars = store.scalars(id);
    refine::Sample smp;
    if (s.categorical) {
      const auto it = scalars.find("regime");
      if (it == scalars.end()) return smp;
      if (auto r = analysis::regime_from_code(it->second)) smp = {true, analysis::regime_name(*r), 0};
      return smp;
    }
    const auto it = scalars.find(s.by);
    if (it != scalars.end() && std::isfinite(it->second)) smp = {true, "", it->second};
    return smp;
  };
}

}  // namespace pipeflow
