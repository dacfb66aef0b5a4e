// `pipeflow plan | run | resume | status | query | export`: campaigns over the results database.
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <thread>

#include "db/store.hpp"
#include "cli/commands.hpp"
#include "cli/common.hpp"
#include "sweep/campaign_runs.hpp"
#include "sweep/cost_probe.hpp"
#include "sweep/mpi_campaign.hpp"
#include "sweep/campaign_rounds.hpp"
#include "sweep/refine_runs.hpp"
#include "sweep/replicate_spec.hpp"
#include "sweep/replicate_table.hpp"
#include "sweep/run_export.hpp"
#include "sweep/run_table.hpp"
#include "sweep/scene_run.hpp"
#include "sweep/scheduler.hpp"
#include "sweep/spec.hpp"

namespace pipeflow {

namespace {


std::string text_of(const db::Value& v) {
  if (std::holds_alternative<std::nullptr_t>(v)) return "";
  if (auto* i = std::get_if<std::int64_t>(&v)) return std::to_string(*i);
  if (auto* d = std::get_if<double>(&v)) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.10g", *d);
    return buf;
  }
  return std::get<std::string>(v);
}

Json json_of(const db::Value& v) {
  if (std::holds_alternative<std::nullptr_t>(v)) return nullptr;
  if (auto* i = std::get_if<std::int64_t>(&v)) return *i;
  if (auto* d = std::get_if<double>(&v)) return *d;
  return std::get<std::string>(v);
}

void print_table(const db::Table& t, const std::string& format) {
  if (format == "json") {
    Json arr = Json::array();
    for (const auto& row : t.rows) {
      Json o = Json::object();
      for (std::size_t c = 0; c < t.columns.size(); ++c) o[t.columns[c]] = json_of(row[c]);
      arr.push_back(o);
    }
    std::cout << arr.dump(2) << std::endl;
    return;
  }
  if (format == "csv") {
    for (std::size_t c = 0; c < t.columns.size(); ++c) std::cout << (c ? "," : "") << csv_cell(t.columns[c]);
    std::cout << "\n";
    for (const auto& row : t.rows) {
      for (std::size_t c = 0; c < row.size(); ++c) std::cout << (c ? "," : "") << csv_cell(text_of(row[c]));
      std::cout << "\n";
    }
    return;
  }
  // A cell is cut to kWidest characters (its end as "..."), so that one long value (a texture's
  // JSON, an error text) does not push the other columns off the screen; --format csv keeps all.
  constexpr std::size_t kWidest = 40, kGap = 2;  // kGap: blanks between two columns
  const std::string cut = "...";
  std::vector<std::size_t> w(t.columns.size());
  for (std::size_t c = 0; c < t.columns.size(); ++c) w[c] = t.columns[c].size();
  for (const auto& row : t.rows)
    for (std::size_t c = 0; c < row.size(); ++c) w[c] = std::max(w[c], std::min(kWidest, text_of(row[c]).size()));
  auto cell = [&](const std::string& s, std::size_t c) {
    std::string x = s.size() > kWidest ? s.substr(0, kWidest - cut.size()) + cut : s;
    std::cout << x << std::string(w[c] - x.size() + kGap, ' ');
  };
  for (std::size_t c = 0; c < t.columns.size(); ++c) cell(t.columns[c], c);
  std::cout << "\n";
  for (const auto& row : t.rows) {
    for (std::size_t c = 0; c < row.size(); ++c) cell(text_of(row[c]), c);
    std::cout << "\n";
  }
}

/// The options `run` and `resume` share, and the scheduler options they make.
struct SessionOptions {
  int threads = 0;
  long max_runs = -1;
  double checkpoint_every = SchedulerOptions{}.checkpoint_every;
  bool mpi = false;
  double worker_timeout = SchedulerOptions{}.worker_timeout;
  SchedulerOptions scheduler() const {
    SchedulerOptions o;
    o.threads = threads;
    o.max_runs = max_runs;
    o.checkpoint_every = checkpoint_every;
    o.worker_timeout = worker_timeout;
    o.live = isatty(2) != 0;
    return o;
  }
};

void add_session_options(CLI::App* cmd, SessionOptions& o) {
  cmd->add_option("--threads", o.threads, "Engines at once (default: all cores)")->check(CLI::NonNegativeNumber);
  cmd->add_option("--max-runs", o.max_runs, "Run at most this many runs now")->check(CLI::NonNegativeNumber);
  cmd->add_option("--checkpoint-every", o.checkpoint_every, "Wall seconds between checkpoints of a run")
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--mpi", o.mpi,
                std::string("Run as one rank of an MPI job: mpirun -n N pipeflow ... --mpi. Rank 0 keeps the database and "
                            "hands out runs; ranks 1..N-1 each run --threads engines (docs/cluster.md)") +
                    (mpi_built() ? "" : " [not in this build: no MPI found]"));
  cmd->add_option("--worker-timeout", o.worker_timeout,
                  "With --mpi: a worker rank silent this many seconds is taken for dead and its runs are handed out "
                  "again from their checkpoints (needs mpirun --enable-recovery; default 60)")
      ->check(CLI::PositiveNumber);
}

/// One `run` or `resume` session: `prepare` validates, locks and registers (on rank 0 only in MPI
/// mode), then the campaign runs locally or as this rank of an MPI job; the closing summary and
/// the exit code come from rank 0 (or the local process).
void run_session(const std::function<SessionTarget()>& prepare, const SessionOptions& o) {
  const SchedulerOptions opt = o.scheduler();
  install_stop_handlers();
  if (o.mpi) {
    const MpiOutcome r = run_campaign_mpi(prepare, opt);
    if (!r.coordinator) return;
    if (int code = finish_report(r.report, r.db_path)) throw CLI::RuntimeError(code);
    return;
  }
  const SessionTarget t = prepare();
  // A campaign with a refine or replicates block goes on round by round (sweep/campaign_rounds.hpp);
  // one without runs as before. (In MPI mode rank 0 does the same: sweep/mpi_campaign.cpp.)
  const SchedulerReport r = run_campaign_rounds(t.db_path, t.campaign, opt);
  if (int code = finish_report(r, t.db_path)) throw CLI::RuntimeError(code);
}

void add_plan_command(CLI::App& app) {
  struct O { std::string spec, db; bool json = false, no_probe = false; unsigned threads = 0; };
  auto o = std::make_shared<O>();
  auto* cmd = app.add_subcommand("plan", "Show a campaign's runs, what is already done, and an estimate of its cost");
  cmd->add_option("spec", o->spec, "Campaign spec (JSON; see docs/campaigns.md)")->required();
  cmd->add_option("--db", o->db, "Results database (default results/<name>.sqlite)");
  cmd->add_option("--threads", o->threads, "Cores the estimate assumes, as for run (default: all cores)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--no-probe", o->no_probe,
                "Estimate without running a few of the campaign's scenes for a moment (a fixed rate instead)");
  cmd->add_flag("--json", o->json, "Machine-readable output");
  cmd->callback([o]() {
    const Campaign c = load_campaign(o->spec);
    const std::string path = o->db.empty() ? default_results_file(c.name) : o->db;
    long already = 0;
    std::vector<bool> done(c.runs.size(), false);
    if (std::filesystem::exists(path)) {
      db::Reader store = open_results_to_read(path);
      for (std::size_t k = 0; k < c.runs.size(); ++k) {
        auto info = store.run(c.runs[k].run_id);
        if (info && info->state == db::kDone) ++already, done[k] = true;
      }
    }
    const unsigned cores = o->threads ? o->threads : std::max(1u, std::thread::hardware_concurrency());
    CostEstimate e = estimate_cost(c, already, cores);
    // The wall time from the campaign's own scenes, run for a moment here (sweep/cost_probe.hpp).
    CostProbe probe;
    if (!o->no_probe && already < static_cast<long>(c.runs.size())) {
      probe = probe_cost(c);
      for (std::size_t k = 0; k < c.runs.size(); ++k)
        if (done[k]) probe.runs[k].seconds = 0;
      e.wall_seconds = campaign_seconds(c, probe, cores);
    }
    const auto refine = refine_of(c);
    Json axes = Json::array();
    for (const auto& a : c.axes) axes.push_back({{"path", a.path}, {"values", a.values.size()}, {"zip", a.zip_group >= 0}});
    Json j{{"campaign", c.name}, {"runs", c.runs.size()}, {"excluded", c.excluded}, {"axes", axes},
           {"already_done", already}, {"database", path}, {"particle_steps", e.particle_steps},
           {"particle_steps_to_do", e.particle_steps_to_do}, {"throughput_per_core", e.throughput_per_core},
           {"cores", e.cores}, {"estimated_wall_seconds", e.wall_seconds},
           {"estimate_from", probe.probed.empty() ? "a fixed rate" : "probe"}};
    Json probed = Json::array();
    for (const auto& p : probe.probed)
      probed.push_back({{"run_id", c.runs[p.run].run_id}, {"setup_seconds", p.setup_seconds},
                        {"particle_steps_per_second", p.steps_per_second}, {"later_cost_factor", p.later_cost_factor}});
    if (probe.probed.empty()) j["throughput_per_core"] = e.throughput_per_core;
    else j["probed"] = probed;
    if (refine)
      j["refine"] = {{"axes", {refine->x_axis, refine->y_axis}}, {"by", refine->by}, {"rounds", refine->rounds},
                     {"max_runs", refine->max_runs}};
    const auto reps = replicates_of(c.spec);
    if (reps)
      j["replicates"] = {{"result", reps->result}, {"stderr_rel", reps->rule.stderr_rel}, {"min", reps->rule.min},
                         {"max", reps->rule.max}};
    if (o->json) {
      std::cout << j.dump(2) << std::endl;
      return;
    }
    std::printf("campaign %s: %zu runs%s (%zu excluded)\n", c.name.c_str(), c.runs.size(),
                refine ? " in the base grid" : "", c.excluded);
    for (const auto& a : c.axes)
      std::printf("  %-28s %3zu values%s\n", a.path.c_str(), a.values.size(), a.zip_group >= 0 ? " (zip)" : "");
    if (refine)
      std::printf("refine: up to %ld more runs in %d rounds over %s x %s by %s (not in the estimate)\n",
                  refine->max_runs, refine->rounds, refine->x_axis.c_str(), refine->y_axis.c_str(), refine->by.c_str());
    if (reps)
      std::printf("replicates: %zu to %zu seeds per point until the seed-to-seed standard error of %s is <= %g of |mean| "
                  "(up to %zu more runs per point, not in the estimate)\n",
                  reps->rule.min, reps->rule.max, reps->result.c_str(), reps->rule.stderr_rel, reps->rule.max - 1);
    std::printf("already done in %s: %ld%s\n", path.c_str(), already, refine || reps ? " (of the base grid)" : "");
    std::printf("work: %.3g particle-steps in all, %.3g to do\n", e.particle_steps, e.particle_steps_to_do);
    if (probe.probed.empty()) {
      std::printf("estimate: %s on %u cores at a fixed %.3g particle-steps/s per core (--no-probe)\n",
                  eta_text(e.wall_seconds).c_str(), e.cores, e.throughput_per_core);
      return;
    }
    double lo = INFINITY, hi = 0;
    double f_lo = INFINITY, f_hi = 0;
    for (const auto& p : probe.probed) {
      lo = std::min(lo, p.steps_per_second), hi = std::max(hi, p.steps_per_second);
      f_lo = std::min(f_lo, p.later_cost_factor), f_hi = std::max(f_hi, p.later_cost_factor);
    }
    std::printf("estimate: %s on %u cores, from %zu of its scenes run here for a moment: %.3g-%.3g particle-steps/s "
                "per core at first; over a whole run, %.2g-%.2g times the cost per simulated second of those first moments (docs/campaigns.md, \"The estimate\")\n",
                eta_text(e.wall_seconds).c_str(), e.cores, probe.probed.size(), lo, hi, f_lo, f_hi);
  });
}

void add_run_command(CLI::App& app) {
  struct O { std::string spec, db; SessionOptions session; };
  auto o = std::make_shared<O>();
  auto* cmd = app.add_subcommand("run", "Register a campaign and run every run not yet done");
  cmd->add_option("spec", o->spec, "Campaign spec (JSON; see docs/campaigns.md)")->required();
  cmd->add_option("--db", o->db, "Results database (default results/<name>.sqlite)");
  add_session_options(cmd, o->session);
  cmd->callback([o]() {
    run_session([o]() {
      const Campaign c = load_campaign(o->spec);  // validated before anything is written
      const std::string path = o->db.empty() ? default_results_file(c.name) : o->db;
      auto lock = lock_results(path);
      db::Store store = create_results(path);
      register_decided_runs(store, c);  // with the refined rounds its results already decide
      return SessionTarget{path, c.name, lock};
    }, o->session);
  });
}

void add_resume_command(CLI::App& app) {
  struct O { std::string db, campaign; SessionOptions session; bool retry_failed = false; };
  auto o = std::make_shared<O>();
  auto* cmd = app.add_subcommand("resume", "Continue whatever is unfinished in a results database");
  cmd->add_option("--db", o->db, "Results database")->required();
  cmd->add_option("--campaign", o->campaign, "Only this campaign (default: all)");
  cmd->add_flag("--retry-failed", o->retry_failed,
                "Give every failed run a new set of attempts, also one failed because its process died "
                "while it ran (docs/faults.md, poison runs)");
  add_session_options(cmd, o->session);
  cmd->callback([o]() {
    run_session([o]() {
      db::Store store = open_results_to_write(o->db);
      auto lock = lock_results(o->db);
      resolve_campaign(store, o->campaign, o->db, true);
      if (o->retry_failed)
        std::fprintf(stderr, "pipeflow: %d failed runs get new attempts (--retry-failed)\n",
                     store.retry_failed(o->campaign));
      return SessionTarget{o->db, o->campaign, lock};
    }, o->session);
  });
}

/// A refined campaign's runs and done runs per refine_round (docs/campaigns.md "Refinement");
/// an empty list for a campaign without refinement.
Json refine_rounds(const db::Reader& store, const std::string& campaign) {
  Json rounds = Json::array();
  for (const auto& r : store.runs_per_level(campaign, kRefineRoundAxis))
    rounds.push_back({{"round", r.level}, {"runs", r.runs}, {"done", r.done}});
  return rounds;
}

/// The named columns of `t`, in the order given; InputError naming --columns for a name it lacks.
db::Table only_columns(const db::Table& t, const std::vector<std::string>& names) {
  std::vector<std::size_t> keep;
  for (const auto& n : names) {
    const auto it = std::find(t.columns.begin(), t.columns.end(), n);
    if (it == t.columns.end()) {
      std::string known;
      for (const auto& c : t.columns) known += (known.empty() ? "" : ", ") + c;
      throw InputError({{"--columns", n, "no such column (the table has: " + known + ")"}});
    }
    keep.push_back(static_cast<std::size_t>(it - t.columns.begin()));
  }
  db::Table out;
  for (auto k : keep) out.columns.push_back(t.columns[k]);
  for (const auto& row : t.rows) {
    out.rows.emplace_back();
    for (auto k : keep) out.rows.back().push_back(row[k]);
  }
  return out;
}

/// `status` for people: one line per campaign, its rounds of refinement, then its running and
/// failed runs.
void print_status(const Json& campaigns) {
  for (const auto& c : campaigns) {
    std::printf("%s: %lld pending, %lld running, %lld done, %lld failed\n", c["campaign"].get<std::string>().c_str(),
                c["pending"].get<long long>(), c["running"].get<long long>(), c["done"].get<long long>(),
                c["failed"].get<long long>());
    for (const auto& r : c["refine_rounds"])
      std::printf("  refine_round %lld: %lld runs, %lld done\n", r["round"].get<long long>(), r["runs"].get<long long>(),
                  r["done"].get<long long>());
    for (const auto& r : c["running_runs"])
      std::printf("  running %s  %5.1f%%\n", r["run_id"].get<std::string>().c_str(), 100 * r["progress"].get<double>());
    for (const auto& r : c["failed_runs"])
      std::printf("  failed  %s  (%d attempts): %s\n", r["run_id"].get<std::string>().c_str(), r["attempts"].get<int>(),
                  r["error"].get<std::string>().c_str());
  }
}

void add_status_command(CLI::App& app) {
  struct O { std::string db; bool json = false, all_done = false, all_final = false; };
  auto o = std::make_shared<O>();
  auto* cmd = app.add_subcommand("status", "Counts of pending, running, done and failed runs per campaign");
  cmd->add_option("--db", o->db, "Results database")->required();
  cmd->add_flag("--json", o->json, "Machine-readable output");
  cmd->add_flag("--all-done", o->all_done,
                "Exit 1 unless every run of the file is done (for scripts, e.g. after mpirun --enable-recovery, "
                "whose own exit status is always 0)");
  cmd->add_flag("--all-final", o->all_final,
                "Exit 1 unless every run of the file is final: done, or failed with its attempts used (for "
                "scripts that resubmit shards, docs/cluster.md)");
  cmd->callback([o]() {
    db::Reader store = open_results_to_read(o->db);
    Json j = Json::array();
    for (const auto& c : store.counts()) {
      Json running = Json::array();
      for (const auto& r : store.runs(c.campaign, db::kRunning))
        running.push_back({{"run_id", r.run_id}, {"progress", r.progress}, {"attempts", r.attempts}});
      Json failed = Json::array();
      for (const auto& r : store.runs(c.campaign, db::kFailed))
        failed.push_back({{"run_id", r.run_id}, {"attempts", r.attempts}, {"error", r.error}});
      j.push_back({{"campaign", c.campaign}, {"pending", c.pending}, {"running", c.running}, {"done", c.done},
                   {"failed", c.failed}, {"running_runs", running}, {"failed_runs", failed},
                   {"refine_rounds", refine_rounds(store, c.campaign)}});
    }
    if (o->json) std::cout << j.dump(2) << std::endl;
    else print_status(j);
    long long not_done = 0;
    for (const auto& c : j)
      not_done += c["pending"].get<long long>() + c["running"].get<long long>() + c["failed"].get<long long>();
    if (o->all_done && not_done > 0) throw CLI::RuntimeError(kExitFailed);
    if (o->all_final)
      for (const auto& r : store.runs())
        if (!run_is_final(r, SchedulerOptions{}.max_attempts)) throw CLI::RuntimeError(kExitFailed);
  });
}

void add_query_command(CLI::App& app) {
  struct O { std::string db, campaign, sql, format = "table"; std::vector<std::string> columns; bool aggregate = false; };
  auto o = std::make_shared<O>();
  auto* cmd = app.add_subcommand("query", "One row per run (grid parameters, state, scalar results), or any SELECT");
  cmd->add_option("--db", o->db, "Results database")->required();
  cmd->add_option("--campaign", o->campaign, "Campaign (default: the only one)");
  cmd->add_option("--sql", o->sql, "A read-only SQL statement (see docs/schema.md)");
  cmd->add_option("--columns", o->columns,
                  "Only these columns of the per-run table, in this order (comma-separated names, e.g. "
                  "run_id,volume_fraction,state,mass_flux_mean)")
      ->delimiter(',');
  cmd->add_flag("--aggregate", o->aggregate,
                "A campaign with replicates: one row per point over its seeds (each result's mean, seed_runs, seeds, "
                "<result>_seed_stderr, <result>_seed_stderr_rel, seed_target_met)");
  cmd->add_option("--format", o->format, "table, csv or json")->check(CLI::IsMember({"table", "csv", "json"}));
  cmd->callback([o]() {
    if (!o->sql.empty() && o->aggregate)
      throw InputError({{"--aggregate", "", "folds the per-run table over seeds; it does not apply to --sql"}});
    if (!o->sql.empty() && !o->columns.empty())
      throw InputError({{"--columns", "", "selects columns of the per-run table; with --sql, name them in the SELECT"}});
    db::Reader store = open_results_to_read(o->db);
    if (!o->sql.empty()) {
      try {
        print_table(store.query(o->sql), o->format);
      } catch (const db::QueryRefused& e) {  // bad input, not a broken file: exit 2, the option named
        throw InputError({{"--sql", o->sql, e.what()}});
      }
      return;
    }
    const std::string name = resolve_campaign(store, o->campaign, o->db);
    db::Table runs = store.campaign_table(name);
    if (o->aggregate) {
      const auto text = store.campaign_spec(name);
      const auto reps = text ? replicates_of(Json::parse(*text)) : std::nullopt;
      const auto axes = store.campaign_axes(name);
      if (!reps || std::find(axes.begin(), axes.end(), kSeedAxis) == axes.end())
        throw InputError({{"--aggregate", name, "campaign " + name + " has no replicates block: one run per point already"}});
      runs = aggregate_seeds(runs, kSeedAxis, reps->result, reps->rule);
    }
    const db::Table t = with_regime_names(std::move(runs));
    print_table(o->columns.empty() ? t : only_columns(t, o->columns), o->format);
  });
}

void add_export_command(CLI::App& app) {
  struct O { std::string db, run, out; };
  auto o = std::make_shared<O>();
  auto* cmd = app.add_subcommand("export", "Write a run's time series and space-time maps as CSV files");
  cmd->add_option("--db", o->db, "Results database")->required();
  cmd->add_option("--run", o->run, "Run id")->required();
  cmd->add_option("--out", o->out, "Output folder")->required();
  cmd->callback([o]() {
    db::Reader store = open_results_to_read(o->db);
    const StoredRun run = load_done_run(store, o->run, o->db);
    export_run(o->out, run.info.params_json, run.scalars, store.series(o->run), run.maps);
    std::printf("run %s exported to %s (timeseries.csv, %zu maps, scene.json, results.json)\n", o->run.c_str(),
                o->out.c_str(), run.maps.size());
  });
}

}  // namespace

void add_campaign_commands(CLI::App& app) {
  add_plan_command(app);
  add_run_command(app);
  add_resume_command(app);
  add_status_command(app);
  add_query_command(app);
  add_export_command(app);
}

}  // namespace pipeflow
