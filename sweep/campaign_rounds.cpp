#include "sweep/campaign_rounds.hpp"

#include <set>

#include "sweep/campaign_runs.hpp"
#include "sweep/refine_runs.hpp"
#include "sweep/replicate_runs.hpp"

namespace pipeflow {

DecidedRuns decided_runs(const Campaign& c, const db::Reader* results, int max_attempts) {
  DecidedRuns d;
  for (const auto& a : c.axes) d.axes.push_back(a.path);
  const auto spec = refine_of(c);
  const auto reps = replicates_of(c.spec);
  if (!spec && !reps) {
    d.runs = grid_runs(c);
    return d;
  }
  // The points: the base grid, and with a refine block every refined run decided so far.
  std::vector<CampaignRun> points;
  if (spec) {
    d.axes.push_back(kRefineRoundAxis);
    const RefineOutcome unknown = [](const std::string&) { return std::optional<refine::Sample>{}; };
    RefinementPlan plan = plan_refinement(c, *spec, results ? store_outcome(*results, *spec, max_attempts) : unknown);
    for (auto& r : plan.runs) points.push_back(std::move(r.run));
    d.complete = plan.complete;
  } else {
    points = c.runs;
  }
  // Replicates begin once the refinement has decided its last round.
  std::vector<CampaignRun> seeds;
  if (reps) {
    d.axes.push_back(kSeedAxis);
    const Json base = c.spec.contains("base") ? c.spec["base"] : Json::object();
    if (d.complete) {
      const ReplicateOutcome unknown = [](const std::string&) { return std::optional<std::optional<double>>{}; };
      ReplicatePlan plan = plan_replicates(points, base, *reps,
                                           results ? store_replicate_outcome(*results, *reps, max_attempts) : unknown);
      seeds = std::move(plan.runs);
      d.complete = plan.complete;
    } else {
      for (auto& p : points) p.grid_values.emplace_back(kSeedAxis, p.scene.initial.seed);
    }
  }
  std::set<std::string> ids;
  auto add_run = [&](const CampaignRun& r) {
    if (!ids.insert(r.run_id).second) return;
    db::Store::NewRun n{r.run_id, r.params.dump(), {}, static_cast<std::int64_t>(d.runs.size())};
    for (const auto& [path, value] : r.grid_values) n.grid_values[path] = value.dump();
    d.runs.push_back(std::move(n));
  };
  for (const auto& r : points) add_run(r);
  for (const auto& r : seeds) add_run(r);
  return d;
}

DecidedRuns shard_slice(DecidedRuns d, const db::Reader* results, long shards, long index, int max_attempts) {
  std::erase_if(d.runs, [&](const db::Store::NewRun& r) {
    if (r.position % shards != index) return true;
    const auto info = results ? results->run(r.run_id) : std::nullopt;
    return info && run_is_final(*info, max_attempts);
  });
  return d;
}

std::size_t register_decided_runs(db::Store& store, const Campaign& c, int max_attempts) {
  const DecidedRuns d = decided_runs(c, &store, max_attempts);
  store.register_campaign(c.name, c.spec.dump(), d.axes, d.runs);
  return d.runs.size();
}

bool register_next_rounds(db::Store& store, const std::string& campaign, int max_attempts) {
  const std::vector<std::string> names = campaign.empty() ? store.campaigns() : std::vector<std::string>{campaign};
  bool added = false;
  for (const auto& name : names) {
    const auto text = store.campaign_spec(name);
    if (!text) continue;
    const Json spec = Json::parse(*text);
    if (!spec.is_object() || !(spec.contains("refine") || spec.contains("replicates"))) continue;
    const Campaign c = campaign_from_json(spec);
    const std::size_t before = store.runs(name).size();
    added |= register_decided_runs(store, c, max_attempts) > before;
  }
  return added;
}

std::optional<SchedulerOptions> begin_next_round(RunLedger& ledger, const std::string& campaign,
                                                 const SchedulerOptions& session) {
  const SchedulerReport so_far = ledger.report();
  if (stop_requested() || ledger.broken() || so_far.unsaved > 0 || so_far.interrupted > 0) return std::nullopt;
  std::optional<SchedulerOptions> next = ledger.budget_for_next_round(session);
  if (!next || !register_next_rounds(ledger.store(), campaign, next->max_attempts)) return std::nullopt;
  return next;
}

SchedulerReport run_campaign_rounds(const std::string& db_path, const std::string& campaign,
                                    const SchedulerOptions& options) {
  db::Store store = db::Store::open(db_path);
  RunLedger ledger(store, db_path);
  run_campaign(ledger, campaign, options);
  while (const std::optional<SchedulerOptions> next = begin_next_round(ledger, campaign, options))
    run_campaign(ledger, campaign, *next);
  return ledger.report();
}

}  // namespace pipeflow
