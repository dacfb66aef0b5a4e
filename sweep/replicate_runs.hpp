// A campaign's replicate runs (docs/campaigns.md "Replicates"): for every point of the base grid
// (and of its refinement), seeds 2, 3, ... until the seed-to-seed error of the result meets the
// target or `max` seeds ran (sweep/replicates.hpp decides how many), replayed from the store's
// results so that the same spec always gives the same runs.
#pragma once
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "db/store.hpp"
#include "sweep/replicate_spec.hpp"
#include "sweep/spec.hpp"

namespace pipeflow {

/// What the rule may know of a run: nullopt while it may still change (not registered, pending,
/// running, failed with attempts left); else its final value (nullopt inside: failed for good or
/// without the result).
using ReplicateOutcome = std::function<std::optional<std::optional<double>>(const std::string& run_id)>;

struct ReplicatePlan {
  std::vector<CampaignRun> runs;  ///< the new seeds of every point in order (seed 1, the point's own run, not included)
  bool complete = false;          ///< every point is finished: target met or max seeds
};

/// The seeds of every point decided so far: a point's seeds 1..m are final before its next are
/// decided, from their values alone. `base` is the spec's base scene; a point's grid values (a
/// refine_round among them is not a scene path) give its scene; seed k runs with initial.seed =
/// the point's seed + k - 1; seeds 1..min are decided at once. Every run's grid values end with
/// initial.seed (the points' own too: they are given the value here).
ReplicatePlan plan_replicates(std::vector<CampaignRun>& points, const Json& base, const ReplicateSpec& spec,
                              const ReplicateOutcome& outcome);

/// The outcomes a results file holds (`max_attempts` as for refinement).
ReplicateOutcome store_replicate_outcome(const db::Reader& store, const ReplicateSpec& spec, int max_attempts);

}  // namespace pipeflow
