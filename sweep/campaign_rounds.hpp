// A campaign's runs round by round: the base grid, then the rounds that a refine block
// (sweep/refine_runs.hpp) and a replicates block (sweep/replicate_runs.hpp) add, each decided
// from the results of the rounds before it. What `run`, `merge` and `shard --from` register, and
// the session loop that runs a round, registers the next and runs it (docs/campaigns.md
// "Refinement", "Replicates").
#pragma once
#include <optional>
#include <string>
#include <vector>

#include "db/store.hpp"
#include "sweep/run_ledger.hpp"
#include "sweep/scheduler.hpp"
#include "sweep/spec.hpp"

namespace pipeflow {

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
std::size_t register_decided_runs(db::Store& store, const Campaign& c, int max_attempts = SchedulerOptions{}.max_attempts);

/// Registers the next decided round (of refinement or replicates) of the campaign named (every
/// campaign with such a block when empty), in one transaction; whether any run was added.
/// begin_next_round calls it once nothing is left to run, `merge` after merging shards.
bool register_next_rounds(db::Store& store, const std::string& campaign, int max_attempts);

/// The step between two rounds of a session, local or MPI: once everything before is final, the
/// next round of `campaign` ("" for all) registered through the ledger's file; the options to run
/// it with (RunLedger::budget_for_next_round), or nullopt when there is none to run now. A round is
/// computed only from final outcomes, so nothing is registered after a stop, a write error or an
/// interrupted run (the next session continues from here and reaches the same points), nor once
/// --max-runs is used up. A StoreError while registering propagates.
std::optional<SchedulerOptions> begin_next_round(RunLedger& ledger, const std::string& campaign,
                                                 const SchedulerOptions& session);

/// run_campaign, then, for the campaign named (every campaign when empty) that has a refine or a
/// replicates block, each next round (begin_next_round) run in turn on the same ledger. The caller
/// holds the run lock.
SchedulerReport run_campaign_rounds(const std::string& db_path, const std::string& campaign,
                                    const SchedulerOptions& options);

}  // namespace pipeflow
