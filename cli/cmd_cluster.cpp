// `pipeflow shard | merge | slurm`: a campaign split into K disjoint slices that run as separate
// jobs (e.g. a Slurm job array), each into its own results file, merged afterwards.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>

#include "db/store.hpp"
#include "cli/commands.hpp"
#include "cli/common.hpp"
#include "sweep/campaign_rounds.hpp"
#include "sweep/scheduler.hpp"
#include "sweep/spec.hpp"

namespace pipeflow {

namespace {

/// The binary a job script names: an installed pipeflow of this version when there is one (the
/// configured prefix's, then the .deb's /usr/bin), which outlives build trees, else this binary.
std::string job_binary() {
  const std::string self = std::filesystem::canonical("/proc/self/exe").string();
  for (const std::string& candidate : {std::string(PIPEFLOW_INSTALLED_BINARY), std::string("/usr/bin/pipeflow")}) {
    std::error_code ec;
    const auto path = std::filesystem::canonical(candidate, ec);
    if (ec || !std::filesystem::is_regular_file(path)) continue;
    if (path.string() == self) return self;
    FILE* p = popen(("'" + path.string() + "' --version 2>/dev/null").c_str(), "r");
    if (!p) continue;
    char line[128] = {0};
    const bool read = std::fgets(line, sizeof line, p) != nullptr;
    pclose(p);
    if (read && std::string(line) == "pipeflow " PIPEFLOW_VERSION "\n") return path.string();
  }
  return self;
}

std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

void add_shard_command(CLI::App& app) {
  struct O {
    std::string spec, db, from;
    long shards = 1, index = 0;
    int threads = 0;
    double ck = SchedulerOptions{}.checkpoint_every;
  };
  auto o = std::make_shared<O>();
  auto* cmd = app.add_subcommand("shard", "Run the I-th of K disjoint slices of a campaign into its own database");
  cmd->add_option("spec", o->spec, "Campaign spec (JSON)")->required();
  cmd->add_option("--shards", o->shards, "Number of slices K")->required()->check(CLI::PositiveNumber);
  cmd->add_option("--index", o->index, "This slice, 0 <= I < K")->required()->check(CLI::NonNegativeNumber);
  cmd->add_option("--db", o->db, "Results database of this slice")->required();
  cmd->add_option("--from", o->from,
                  "Merged results file whose results decide the next rounds of refinement and replicates "
                  "(its final runs are not run again)");
  cmd->add_option("--threads", o->threads, "Engines at once (default: all cores)")->check(CLI::NonNegativeNumber);
  cmd->add_option("--checkpoint-every", o->ck, "Wall seconds between checkpoints of a run")->check(CLI::PositiveNumber);
  cmd->callback([o]() {
    if (o->index >= o->shards)
      throw InputError({{"--index", std::to_string(o->index), "must be below --shards " + std::to_string(o->shards)}});
    const Campaign c = load_campaign(o->spec);
    SchedulerOptions opt;
    opt.threads = o->threads;
    opt.checkpoint_every = o->ck;
    // The slice is decided before this file is touched (a bad --from writes nothing), and the
    // merged file is closed again before any run starts. It is read as a snapshot: no merge
    // writes it while a round's shards run (the Slurm script merges after the array).
    DecidedRuns all, slice;
    {
      std::optional<db::Reader> from;
      if (!o->from.empty()) {
        std::error_code missing;  // either file may not exist yet: then they are not the same
        if (std::filesystem::equivalent(o->from, o->db, missing))
          throw InputError({{"--from", o->from, "is this shard's own --db; give the file the shards were merged into"}});
        try {
          from.emplace(open_results_to_read(o->from, "--from", true));
        } catch (const db::StoreError& e) {  // not a results file, or of another schema version
          throw InputError({{"--from", o->from, e.what()}});
        }
      }
      all = decided_runs(c, from ? &*from : nullptr, opt.max_attempts);
      slice = shard_slice(all, from ? &*from : nullptr, o->shards, o->index, opt.max_attempts);
    }
    const auto lock = lock_results(o->db);
    {
      db::Store store = create_results(o->db);
      store.register_campaign(c.name, c.spec.dump(), slice.axes, slice.runs);
    }
    std::fprintf(stderr, "pipeflow: shard %ld of %ld: %zu runs to do of the %zu decided%s\n", o->index, o->shards,
                 slice.runs.size(), all.runs.size(), !o->from.empty() ? (" (runs final in " + o->from + " left out)").c_str() : "");
    if (!all.complete)
      std::fprintf(stderr, "pipeflow: more rounds (refinement or replicates) follow from these runs' results: merge the "
                   "shards, then run each shard again with --from the merged file\n");
    install_stop_handlers();
    const SchedulerReport r = run_campaign(o->db, c.name, opt);
    if (int code = finish_report(r, o->db)) throw CLI::RuntimeError(code);
  });
}

void add_merge_command(CLI::App& app) {
  struct O { std::string into; std::vector<std::string> sources; };
  auto o = std::make_shared<O>();
  auto* cmd = app.add_subcommand("merge", "Merge shard databases into one (idempotent, by run id)");
  cmd->add_option("--into", o->into, "Target database (created if missing)")->required();
  cmd->add_option("sources", o->sources, "Shard databases")->required();
  cmd->callback([o]() {
    // Every source is checked before anything is written: a missing or foreign file is bad
    // input (exit 2), and no other source is merged, nor the target created.
    for (const auto& src : o->sources) {
      try {
        open_results_to_read(src, "sources");
      } catch (const db::StoreError& e) {  // not a results file, or of another schema version
        throw InputError({{"sources", src, e.what()}});
      }
    }
    const auto lock = lock_results(o->into);
    db::Store store = create_results(o->into);
    for (const auto& src : o->sources) {
      if (std::filesystem::equivalent(src, o->into)) continue;
      const auto r = store.merge_from(src);
      std::printf("merged %s: %lld new runs, %lld runs' results copied\n", src.c_str(),
                  static_cast<long long>(r.runs_added), static_cast<long long>(r.results_copied));
    }
    // The merged results may decide further rounds of refinement or replicates: registered here
    // (pending), as a local `run` would have them, for `shard --from` and `status`.
    if (register_next_rounds(store, "", SchedulerOptions{}.max_attempts))
      std::printf("registered the runs of the next round (refinement or replicates) that the merged results decide\n");
    for (const auto& c : store.counts())
      std::printf("%s: %lld pending, %lld running, %lld done, %lld failed\n", c.campaign.c_str(),
                  static_cast<long long>(c.pending), static_cast<long long>(c.running),
                  static_cast<long long>(c.done), static_cast<long long>(c.failed));
  });
}

struct SlurmOptions {
  std::string spec, partition, time = "24:00:00", dir = "results", out, pipeflow;
  long shards = 1;
  int cpus = 0;
};

/// The job-array script of `pipeflow slurm` for campaign `c` (docs/cluster.md): the array of
/// shard tasks, the dependent merge job that submits the script again, the restarts of a shard
/// process that dies. `script` is the script's own path ("" when it goes to stdout).
std::string slurm_script(const SlurmOptions& opt, const Campaign& c, const std::string& bin, const std::string& dir,
                         const std::string& merged, const std::string& script, bool rounds) {
  const std::string partition = opt.partition.empty() ? std::string() : " --partition=" + opt.partition;
  std::ostringstream s;
  s << "#!/bin/bash\n"
    << "# pipeflow campaign '" << c.name << "': " << c.runs.size() << " runs" << (rounds ? " in the base grid" : "")
    << " in " << opt.shards << " shards. Submit with: sbatch THIS_SCRIPT\n"
    << "# Each array task runs one shard into its own SQLite file; a dependent job merges them into\n"
    << "# " << merged << ".\n"
    << "# While the merged file has runs that are not final (a task that died, or the next round of\n"
    << "# refinement or replicates that the merged results decide) and the merge brought progress,\n"
    << "# the merge job submits this script again; each task then continues its shard from its\n"
    << "# checkpoints, or takes its slice of the next round (shard --from the merged file).\n"
    << "# By hand: sbatch --array=I THIS_SCRIPT runs task I again.\n"
    << "#SBATCH --job-name=pf-" << c.name << "\n"
    << "#SBATCH --array=0-" << opt.shards - 1 << "\n"
    << "#SBATCH --ntasks=1\n"
    << "#SBATCH --time=" << opt.time << "\n"
    << "#SBATCH --signal=B:INT@120\n";
  if (!opt.partition.empty()) s << "#SBATCH --partition=" << opt.partition << "\n";
  if (opt.cpus > 0) s << "#SBATCH --cpus-per-task=" << opt.cpus << "\n";
  // Appended: each array submitted again (the next round, a task interrupted) writes to the same
  // log, and the earlier sessions' lines are what a user reads to see why a task was re-run.
  s << "#SBATCH --output=" << dir << "/shard-%a.log\n"
    << "#SBATCH --open-mode=append\n"
    << "set -uo pipefail\n"
    << "bin=" << shell_quote(bin) << "\n"
    << "dir=" << shell_quote(dir) << "\n"
    << "merged=" << shell_quote(merged) << "\n"
    << "script=" << shell_quote(script) << "\n"
    << "if [ \"${1:-}\" = merge ]; then\n"
    << "  # The merge job (bash THIS_SCRIPT merge): merge, then submit the array again while runs are\n"
    << "  # left and this merge brought progress (runs registered, done, or failed attempts).\n"
    << "  progress() { [ -e \"$merged\" ] && \"$bin\" query --db \"$merged\" --format csv --sql \\\n"
    << "    \"SELECT count(*), sum(state = 'done'), total(CASE WHEN state = 'failed' THEN attempts END) FROM runs\" | tail -1; }\n"
    << "  before=$(progress)\n"
    << "  \"$bin\" merge --into \"$merged\" \"$dir\"/shard-*.sqlite || exit 1\n"
    << "  if \"$bin\" status --db \"$merged\" --all-final >/dev/null; then echo \"pipeflow: campaign complete: $merged\"; exit 0; fi\n"
    << "  if [ \"$(progress)\" = \"$before\" ]; then\n"
    << "    echo \"pipeflow: runs are left but this merge brought no progress; not submitting again (see the shard logs)\"; exit 1\n"
    << "  fi\n"
    << "  if [ -z \"$script\" ]; then echo \"pipeflow: runs are left: submit the script again (sbatch SCRIPT)\"; exit 0; fi\n"
    << "  exec sbatch \"$script\"\n"
    << "fi\n"
    << "db=\"$dir/shard-${SLURM_ARRAY_TASK_ID}.sqlite\"\n"
    << "threads=${SLURM_CPUS_PER_TASK:-0}\n"
    << "from=()\n"
    << "[ -e \"$merged\" ] && from=(--from \"$merged\")  # a later round: the merged results decide it\n"
    << "# Task 0 queues the merge, to run once every task of the array has ended.\n"
    << "if [ \"$SLURM_ARRAY_TASK_ID\" = 0 ]; then\n";
  if (script.empty())
    s << "  sbatch --dependency=afterany:\"$SLURM_ARRAY_JOB_ID\" --job-name=pf-" << c.name << "-merge" << partition
      << " --output=\"$dir/merge.log\" --wrap \"$(printf '%q ' \"$bin\" merge --into \"$merged\") $(printf '%q' \"$dir\")/shard-*.sqlite\"\n";
  else
    s << "  sbatch --dependency=afterany:\"$SLURM_ARRAY_JOB_ID\" --job-name=pf-" << c.name << "-merge" << partition
      << " --output=\"$dir/merge.log\" --open-mode=append --wrap \"bash $(printf '%q' \"$script\") merge\"\n";
  s << "fi\n"
    << "# --signal=B:INT@120 gives the engines two minutes to checkpoint before the time limit. On an\n"
    << "# existing shard file `shard` continues it (interrupted runs from their checkpoints).\n"
    << "# A shard process that dies of a signal of its own (a crash, an OOM kill) is started again: its\n"
    << "# next start counts that death against the runs it had in flight, fails a run at its third\n"
    << "# death in a row (docs/faults.md, poison runs) and goes on with the others. The cap ends a task\n"
    << "# whose every run kills it after two such runs; the merge job submits the rest again.\n"
    << "interrupted=0 pid=\n"
    << "trap 'interrupted=1; kill -INT $pid 2>/dev/null' INT TERM\n"
    << "for restart in 0 1 2 3 4 5 6; do\n"
    << "  \"$bin\" shard " << shell_quote(std::filesystem::absolute(opt.spec).string()) << " --shards " << opt.shards
    << " --index \"$SLURM_ARRAY_TASK_ID\" --db \"$db\" --threads \"$threads\" ${from[@]+\"${from[@]}\"} &\n"
    << "  pid=$!\n"
    << "  wait $pid; rc=$?\n"
    << "  if [ $interrupted = 1 ]; then wait $pid; exit $?; fi  # interrupted: let the engines checkpoint\n"
    << "  [ $rc -gt 128 ] || exit $rc\n"
    << "  echo \"pipeflow: the shard process died (exit $rc, signal $((rc - 128))); starting it again\"\n"
    << "done\n"
    << "exit $rc\n";
  return s.str();
}

void add_slurm_command(CLI::App& app) {
  auto o = std::make_shared<SlurmOptions>();
  auto* cmd = app.add_subcommand("slurm", "Write a Slurm job-array script that runs the shards and merges them");
  cmd->add_option("spec", o->spec, "Campaign spec (JSON)")->required();
  cmd->add_option("--shards", o->shards, "Number of array tasks K")->required()->check(CLI::PositiveNumber);
  cmd->add_option("--partition", o->partition, "Slurm partition");
  cmd->add_option("--time", o->time, "Time limit per task (Slurm format, default 24:00:00)");
  cmd->add_option("--cpus", o->cpus, "CPUs per task (default: Slurm's; engines = cpus)")->check(CLI::NonNegativeNumber);
  cmd->add_option("--dir", o->dir, "Folder for the shard and merged databases (default results)");
  cmd->add_option("--pipeflow", o->pipeflow,
                  "Path of the pipeflow binary on the cluster (default: the installed one of this version, else this one)");
  cmd->add_option("--out", o->out, "Write the script here (default: stdout)");
  cmd->callback([o]() {
    const Campaign c = load_campaign(o->spec);  // validated now, not on the cluster
    std::string bin = o->pipeflow;
    if (bin.empty()) bin = job_binary();
    const std::string dir = std::filesystem::absolute(o->dir + "/" + c.name).string();
    const std::string merged = dir + "/" + c.name + ".sqlite";
    // The merge job submits the script again for the next round: it needs the script's path.
    const std::string script = o->out.empty() ? std::string() : std::filesystem::absolute(o->out).string();
    const bool rounds = c.spec.contains("refine") || c.spec.contains("replicates");
    if (rounds && script.empty())
      std::fprintf(stderr, "pipeflow: warning: without --out the merge job cannot submit this script again for the "
                   "next round of refinement or replicates; submit it by hand after each merge (sbatch SCRIPT)\n");
    std::filesystem::create_directories(dir);  // Slurm opens the --output files before the script runs
    const std::string text = slurm_script(*o, c, bin, dir, merged, script, rounds);
    if (o->out.empty()) {
      std::cout << text;
    } else {
      write_output_file("--out", o->out, text);
      std::filesystem::permissions(o->out, std::filesystem::perms::owner_exec, std::filesystem::perm_options::add);
      std::fprintf(stderr, "wrote %s: sbatch %s\n", o->out.c_str(), o->out.c_str());
    }
  });
}

}  // namespace

void add_cluster_commands(CLI::App& app) {
  add_shard_command(app);
  add_merge_command(app);
  add_slurm_command(app);
}

}  // namespace pipeflow
