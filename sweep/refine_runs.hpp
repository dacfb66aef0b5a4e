// A refined campaign's runs: the base grid (round 0) and the runs each round of refinement adds
// (sweep/refine.hpp decides where), replayed from the store's results so that the same spec
// always gives the same points; their registration; and the session loop that runs a round,
// computes the next one, registers it and runs it (docs/campaigns.md "Refinement").
#pragma once
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "db/store.hpp"
#include "sweep/refine.hpp"
#include "sweep/refine_spec.hpp"
#include "sweep/scheduler.hpp"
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

/// A campaign's runs as far as results decide them: its axes (with refine_round and initial.seed
/// where a block adds them) and its runs, each with its position in the whole list.
struct DecidedRuns {
  std::vector<std::string> axes;
  std::vector<db::Store::NewRun> runs;
  bool complete = true;  ///< no further round can add a run (false: later rounds wait for results)
};

/// The runs of campaign `c` that the results in `results` decide (nullptr: none known): without
/// a refine or replicates block the grid; with a refine block the base grid and every refined run
/// decided so far, each with its refine_round; with a replicates block (once the refinement is
/// decided to its end) every seed decided so far (sweep/replicate_runs.hpp), each with its
/// initial.seed.
DecidedRuns decided_runs(const Campaign& c, const db::Reader* results, int max_attempts);

/// Slice `index` of `shards` of `all` (decided_runs of `results`): the runs whose position is
/// `index` (mod `shards`), so that the slices are disjoint and cover the list whatever machine
/// computes them, less the runs final in `results` (they need no more work).
DecidedRuns shard_slice(DecidedRuns all, const db::Reader* results, long shards, long index, int max_attempts);

/// Registers decided_runs(c, &store) in one transaction. Returns the number of runs registered.
std::size_t register_campaign_refined(db::Store& store, const Campaign& c, int max_attempts = SchedulerOptions{}.max_attempts);

/// Registers the next decided round (of refinement or replicates) of the campaign named (every
/// campaign with such a block when empty), in one transaction (the first form on a connection of
/// its own); whether any run was added. The local loop below and rank 0 of an MPI session call it
/// once nothing is left to run, `merge` after merging shards.
bool register_next_rounds(const std::string& db_path, const std::string& campaign, int max_attempts);
bool register_next_rounds(db::Store& store, const std::string& campaign, int max_attempts);

/// run_campaign, then, for the campaign named (every campaign when empty) that has a refine or a
/// replicates block,
/// the next round once its inputs are final: registered and run, until no round adds a run, the
/// session is stopped, a write fails, or `options.max_runs` is used up. The caller holds the run lock.
SchedulerReport run_campaign_refining(const std::string& db_path, const std::string& campaign,
                                      const SchedulerOptions& options);

}  // namespace pipeflow
