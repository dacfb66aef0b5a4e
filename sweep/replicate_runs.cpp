#include "sweep/replicate_runs.hpp"

#include <algorithm>
#include <cmath>

#include "sweep/refine_runs.hpp"  // kRefineRoundAxis
#include "sweep/scheduler.hpp"     // run_is_final

namespace pipeflow {
namespace {

/// The run of seed `seed` at a point (its grid values over the base scene).
CampaignRun seed_run(const Json& base, const std::vector<std::pair<std::string, Json>>& values, std::uint64_t seed) {
  Json doc = base;
  for (const auto& [path, v] : values)
    if (path != kRefineRoundAxis && path != kSeedAxis) set_json_path(doc, path, v);
  set_json_path(doc, kSeedAxis, seed);
  CampaignRun r;
  r.scene = scene_from_json(doc);
  r.params = scene_to_json(r.scene);
  r.run_id = run_id(r.scene);
  r.grid_values = values;
  r.grid_values.back().second = seed;  // (values end with initial.seed)
  return r;
}

}  // namespace

ReplicatePlan plan_replicates(std::vector<CampaignRun>& points, const Json& base, const ReplicateSpec& spec,
                              const ReplicateOutcome& outcome) {
  ReplicatePlan plan;
  plan.complete = true;
  for (auto& p : points) {
    const std::uint64_t first = p.scene.initial.seed;
    p.grid_values.emplace_back(kSeedAxis, first);
    std::vector<std::string> ids = {p.run_id};
    std::size_t decided = 1;  // seeds whose runs exist (seed 1: the point's own run)
    auto add_seeds = [&](std::size_t want) {
      for (std::size_t k = decided + 1; k <= want; ++k) {
        // A seed cannot make a valid scene invalid: the point's scene was valid.
        CampaignRun r = seed_run(base, p.grid_values, first + k - 1);
        ids.push_back(r.run_id);
        plan.runs.push_back(std::move(r));
      }
      decided = std::max(decided, want);
    };
    add_seeds(spec.rule.min);  // every point gets `min` seeds, whatever they find
    while (true) {
      std::vector<double> values;
      bool final = true;
      for (const auto& id : ids) {
        const auto o = outcome(id);
        if (!o) {
          final = false;
          break;
        }
        if (*o && std::isfinite(**o)) values.push_back(**o);
      }
      if (!final) {
        plan.complete = false;
        break;
      }
      const std::size_t want = replicates::seeds_wanted(decided, values, spec.rule);
      if (want <= decided) break;
      add_seeds(want);
    }
  }
  return plan;
}

ReplicateOutcome store_replicate_outcome(const db::Reader& store, const ReplicateSpec& spec, int max_attempts) {
  return [&store, spec, max_attempts](const std::string& id) -> std::optional<std::optional<double>> {
    const auto info = store.run(id);
    if (!info || !run_is_final(*info, max_attempts)) return std::nullopt;
    if (info->state == db::kFailed) return std::optional<double>{};
    const auto scalars = store.scalars(id);
    const auto it = scalars.find(spec.result);
    if (it == scalars.end() || !std::isfinite(it->second)) return std::optional<double>{};
    return std::optional<double>{it->second};
  };
}

}  // namespace pipeflow
