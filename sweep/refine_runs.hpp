// A refined campaign's runs: the base grid (round 0) and the runs each round of refinement adds
// (sweep/refine.hpp decides where), replayed from the store's results so that the same spec
// always gives the same points (docs/campaigns.md "Refinement"). Their registration, with the
// replicates', and the session loop over rounds are sweep/campaign_rounds.hpp.
#pragma once
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "db/store.hpp"
#include "sweep/refine.hpp"
#include "sweep/refine_spec.hpp"
#include "sweep/spec.hpp"

namespace pipeflow {

/// The grid value that records the round which added a run (0: the base grid); also a column
/// of `query` (it is registered as the campaign's last axis).
inline constexpr const char* kRefineRoundAxis = "refine_round";

struct RefinedRun {
  CampaignRun run;  ///< grid_values end with refine_round
  int round = 0;
};

/// What the rule may know of a run: nullopt while its result may still change (not registered,
/// pending, running, or failed with attempts left); else its sample (absent when it failed for
/// good or lacks the result).
using RefineOutcome = std::function<std::optional<refine::Sample>(const std::string& run_id)>;

struct RefinementPlan {
  std::vector<RefinedRun> runs;  ///< the base grid's runs, then each round's new ones in order
  int rounds_planned = 0;        ///< rounds whose points are decided
  bool complete = false;         ///< no later round can add anything (rounds, budget, or no loss left)
  long refined_points = 0;       ///< points added by the rounds, counted against max_runs
  std::vector<std::string> invalid;  ///< refined points whose scene is invalid: "values: error" (not run)
};

/// Replays the refinement of campaign `c`: round k is computed only when every point of the rounds
/// before it has a final outcome, and depends only on those outcomes.
RefinementPlan plan_refinement(const Campaign& c, const RefineSpec& spec, const RefineOutcome& outcome);

/// The outcomes a results file holds (`max_attempts`: a failed run with fewer attempts may
/// still succeed, so it is not final).
RefineOutcome store_outcome(const db::Reader& store, const RefineSpec& spec, int max_attempts);

}  // namespace pipeflow
