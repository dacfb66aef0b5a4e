#include "sweep/refine_spec.hpp"

#include <algorithm>
#include <set>

#include "analysis/run_analysis.hpp"
#include "sweep/scene_run.hpp"

namespace pipeflow {

namespace {
/// The species whose per-species results (collision_rate_grain_s<k>, radial_u_s<k>, ...) a spec's
/// `by` or `result` may name: k = 0..15. A block is read with the grid's axes only, not its
/// scenes, so the names are those of a bound on the species count rather than of the campaign's
/// own mixtures; a name past it is refused as unknown.
constexpr std::size_t kSpeciesNamedInSpecs = 16;
}  // namespace

bool is_numeric_result(const std::string& name) {
  if (name == "regime") return false;
  // (A default summary holds NaN for what was not measured, which JSON shows as null.)
  const Json summary = summary_to_json(RunSummary{});
  for (auto it = summary.begin(); it != summary.end(); ++it)
    if (it.key() == name) return !it.value().is_string();
  const auto names = analysis::run_scalar_names(kSpeciesNamedInSpecs);
  return std::find(names.begin(), names.end(), name) != names.end();
}

namespace {

/// One entry of refine.axes: a product axis of "grid" whose values are all numbers, at least two
/// of them distinct (a midpoint needs two ends). Returns the path, or "" after an issue.
std::string read_refine_axis(const Json& entry, const std::string& where, const std::vector<Axis>& axes,
                             std::vector<InputIssue>& issues) {
  if (!entry.is_string()) {
    issues.push_back({where, json_brief(entry), "must be the path of a grid axis (a string)"});
    return "";
  }
  const std::string path = entry.get<std::string>();
  const auto it = std::find_if(axes.begin(), axes.end(), [&](const Axis& a) { return a.path == path; });
  if (it == axes.end()) {
    issues.push_back({where, json_brief(entry), "not an axis of \"grid\""});
    return "";
  }
  if (it->zip_group >= 0) {
    issues.push_back({where, json_brief(entry),
                      "a zip axis cannot be refined (its values move with the other lists of its block); "
                      "refine axes must be in \"grid\""});
    return "";
  }
  std::set<double> distinct;
  for (std::size_t k = 0; k < it->values.size(); ++k) {
    if (!it->values[k].is_number()) {
      issues.push_back({where, json_brief(entry),
                        "not a numeric axis: grid." + path + "[" + std::to_string(k) + "] = " +
                            json_brief(it->values[k]) + " is not a number, so it has no midpoints"});
      return "";
    }
    distinct.insert(it->values[k].get<double>());
  }
  if (distinct.size() < 2) {
    issues.push_back({where, json_brief(entry), "needs at least two distinct values in grid." + path + " to refine between"});
    return "";
  }
  return path;
}

}  // namespace

std::optional<RefineSpec> read_refine_block(const Json* block, const std::vector<Axis>& axes,
                                            std::vector<InputIssue>& issues) {
  if (!block) return std::nullopt;
  const std::size_t before = issues.size();
  ObjectReader r(block, "refine", issues);
  if (!block->is_object()) return std::nullopt;
  RefineSpec s;

  const Json* ax = r.raw("axes");
  if (!ax) {
    r.issue("axes", "required: the two numeric grid axes to refine, e.g. [\"volume_fraction\", \"pipe.aspect_ratio\"]");
  } else if (!ax->is_array() || ax->size() != 2) {
    r.issue("axes", "must list exactly two grid axes");
  } else {
    s.x_axis = read_refine_axis((*ax)[0], "refine.axes[0]", axes, issues);
    s.y_axis = read_refine_axis((*ax)[1], "refine.axes[1]", axes, issues);
    if (!s.x_axis.empty() && s.x_axis == s.y_axis)
      issues.push_back({"refine.axes[1]", json_brief((*ax)[1]), "the same axis as refine.axes[0]: name two different axes"});
  }

  if (!r.has("by")) {
    r.issue("by", "required: regime_name, or a numeric result such as mass_flux_mean");
  } else {
    s.by = r.string("by", "");
    s.categorical = s.by == "regime_name";
    if (r.raw("by")->is_string() && !s.categorical && !is_numeric_result(s.by))
      r.issue("by", s.by == "regime"
                        ? "the regime is a category: refine by \"regime_name\""
                        : "not a result a run stores: regime_name, or a numeric result such as mass_flux_mean "
                          "(docs/analysis.md lists them)");
  }

  if (!r.has("rounds")) {
    r.issue("rounds", "required: how many rounds of refinement after the base grid (at least 1)");
  } else {
    const auto rounds = r.integer("rounds", 1);
    if (rounds < 1 || rounds > kMaxRefineRounds)
      r.issue("rounds", "must lie in [1, " + std::to_string(kMaxRefineRounds) + "]");
    s.rounds = static_cast<int>(std::clamp<std::int64_t>(rounds, 1, kMaxRefineRounds));
  }

  if (!r.has("max_runs")) {
    r.issue("max_runs", "required: the most refined runs in all rounds together (at least 1)");
  } else {
    const auto max_runs = r.integer("max_runs", 1);
    if (max_runs < 1 || max_runs > static_cast<std::int64_t>(kMaxRuns))
      r.issue("max_runs", "must lie in [1, " + std::to_string(kMaxRuns) + "]");
    s.max_runs = static_cast<long>(std::clamp<std::int64_t>(max_runs, 1, static_cast<std::int64_t>(kMaxRuns)));
  }

  if (r.has("threshold")) {
    const double t = r.number("threshold", s.threshold);
    if (s.categorical && !s.by.empty())
      r.issue("threshold", "only for a numeric \"by\": a categorical result splits every cell whose corners disagree");
    else if (!(t > 0 && t < 1))
      r.issue("threshold", "must lie in (0, 1): the change across a cell as a fraction of the result's range");
    s.threshold = t;
  }
  r.finish();
  if (issues.size() != before) return std::nullopt;
  return s;
}

std::optional<RefineSpec> refine_of(const Campaign& c) {
  if (!c.spec.is_object() || !c.spec.contains("refine")) return std::nullopt;
  std::vector<InputIssue> issues;
  auto s = read_refine_block(&c.spec["refine"], c.axes, issues);
  if (!issues.empty()) throw InputError(std::move(issues));
  return s;
}

}  // namespace pipeflow
