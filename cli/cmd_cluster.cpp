// `pipeflow shard | merge | slurm`: a campaign split into K disjoint slices that run as separate
// jobs (e.g. a Slurm job array), each into its own results file, merged afterwards.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "db/store.hpp"
#include "cli/commands.hpp"
#include "cli/common.hpp"
#include "sweep/campaign_runs.hpp"
#include "sweep/scheduler.hpp"
#include "sweep/spec.hpp"

namespace pipeflow {

namespace {

std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

void add_shard_command(CLI::App& app) {
  struct O { std::string spec, db; long shards = 1, index = 0; int threads = 0; double ck = 60; };
  auto o = std::make_shared<O>();
  auto* cmd = app.add_subcommand("shard", "Run the I-th of K disjoint slices of a campaign into its own database");
  cmd->add_option("spec", o->spec, "Campaign spec (JSON)")->required();
  cmd->add_option("--shards", o->shards, "Number of slices K")->required()->check(CLI::PositiveNumber);
  cmd->add_option("--index", o->index, "This slice, 0 <= I < K")->required()->check(CLI::NonNegativeNumber);
  cmd->add_option("--db", o->db, "Results database of this slice")->required();
  cmd->add_option("--threads", o->threads, "Engines at once (default: all cores)")->check(CLI::NonNegativeNumber);
  cmd->add_option("--checkpoint-every", o->ck, "Wall seconds between checkpoints of a run")->check(CLI::PositiveNumber);
  cmd->callback([o]() {
    if (o->index >= o->shards)
      throw InputError({{"--index", std::to_string(o->index), "must be below --shards " + std::to_string(o->shards)}});
    const Campaign c = load_campaign(o->spec);
    const auto runs = shard_runs(c, o->shards, o->index);
    const auto lock = lock_results(o->db);
    {
      db::Store store = create_results(o->db);
      register_campaign(store, c, o->shards, o->index);
    }
    std::fprintf(stderr, "pipeflow: shard %ld of %ld: %zu of %zu runs\n", o->index, o->shards, runs.size(), c.runs.size());
    install_stop_handlers();
    SchedulerOptions opt;
    opt.threads = o->threads;
    opt.checkpoint_every = o->ck;
    const SchedulerReport r = run_campaign(o->db, c.name, opt);
    if (int code = finish_report(r, o->db)) throw CLI::RuntimeError(code);
  });
}

void add_merge_command(CLI::App& app) {
  struct O { std::string into; std::vector<std::string> sources; };
  auto o = std::make_shared<O>();
  auto* cmd = app.add_subcommand("merge", "Merge shard databases into one (idempotent, by run id)");
  cmd->add_option("--into", o->into, "Target database (created if missing)")->required();
  cmd->add_option("sources", o->sources, "Shard databases")->required()->check(CLI::ExistingFile);
  cmd->callback([o]() {
    const auto lock = lock_results(o->into);
    db::Store store = create_results(o->into);
    for (const auto& src : o->sources) {
      if (std::filesystem::equivalent(src, o->into)) continue;
      const auto r = store.merge_from(src);
      std::printf("merged %s: %lld new runs, %lld runs' results copied\n", src.c_str(),
                  static_cast<long long>(r.runs_added), static_cast<long long>(r.results_copied));
    }
    for (const auto& c : store.counts())
      std::printf("%s: %lld pending, %lld running, %lld done, %lld failed\n", c.campaign.c_str(),
                  static_cast<long long>(c.pending), static_cast<long long>(c.running),
                  static_cast<long long>(c.done), static_cast<long long>(c.failed));
  });
}

void add_slurm_command(CLI::App& app) {
  struct O { std::string spec, partition, time = "24:00:00", dir = "results", out, pipeflow; long shards = 1; int cpus = 0; };
  auto o = std::make_shared<O>();
  auto* cmd = app.add_subcommand("slurm", "Write a Slurm job-array script that runs the shards and merges them");
  cmd->add_option("spec", o->spec, "Campaign spec (JSON)")->required();
  cmd->add_option("--shards", o->shards, "Number of array tasks K")->required()->check(CLI::PositiveNumber);
  cmd->add_option("--partition", o->partition, "Slurm partition");
  cmd->add_option("--time", o->time, "Time limit per task (Slurm format, default 24:00:00)");
  cmd->add_option("--cpus", o->cpus, "CPUs per task (default: Slurm's; engines = cpus)")->check(CLI::NonNegativeNumber);
  cmd->add_option("--dir", o->dir, "Folder for the shard and merged databases (default results)");
  cmd->add_option("--pipeflow", o->pipeflow, "Path of the pipeflow binary on the cluster (default: this one)");
  cmd->add_option("--out", o->out, "Write the script here (default: stdout)");
  cmd->callback([o]() {
    const Campaign c = load_campaign(o->spec);  // validated now, not on the cluster
    std::string bin = o->pipeflow;
    if (bin.empty()) bin = std::filesystem::canonical("/proc/self/exe").string();
    const std::string spec = std::filesystem::absolute(o->spec).string();
    const std::string dir = o->dir + "/" + c.name;
    std::filesystem::create_directories(dir);  // Slurm opens the --output files before the script runs
    std::ostringstream s;
    s << "#!/bin/bash\n"
      << "# pipeflow campaign '" << c.name << "': " << c.runs.size() << " runs in " << o->shards
      << " shards. Submit with: sbatch THIS_SCRIPT\n"
      << "# Each array task runs one shard into its own SQLite file; a dependent job merges them\n"
      << "# into " << dir << "/" << c.name << ".sqlite.\n"
      << "# A task that dies (time limit, node failure) is resubmitted with: sbatch --array=I THIS_SCRIPT\n"
      << "# and continues from its checkpoints.\n"
      << "#SBATCH --job-name=pf-" << c.name << "\n"
      << "#SBATCH --array=0-" << o->shards - 1 << "\n"
      << "#SBATCH --ntasks=1\n"
      << "#SBATCH --time=" << o->time << "\n"
      << "#SBATCH --signal=B:INT@120\n";
    if (!o->partition.empty()) s << "#SBATCH --partition=" << o->partition << "\n";
    if (o->cpus > 0) s << "#SBATCH --cpus-per-task=" << o->cpus << "\n";
    s << "#SBATCH --output=" << dir << "/shard-%a.log\n"
      << "set -uo pipefail\n"
      << "mkdir -p " << shell_quote(dir) << "\n"
      << "db=" << shell_quote(dir) << "/shard-${SLURM_ARRAY_TASK_ID}.sqlite\n"
      << "threads=${SLURM_CPUS_PER_TASK:-0}\n"
      << "# Task 0 queues the merge, to run once every task of the array has ended (merging is\n"
      << "# idempotent, so a resubmitted task 0 queuing it again is harmless).\n"
      << "if [ \"$SLURM_ARRAY_TASK_ID\" = 0 ]; then\n"
      << "  sbatch --dependency=afterany:\"$SLURM_ARRAY_JOB_ID\" --job-name=pf-" << c.name << "-merge"
      << (o->partition.empty() ? std::string() : " --partition=" + o->partition)
      << " --output=" << shell_quote(dir + "/merge.log") << " --wrap \""
      << bin << " merge --into " << dir << "/" << c.name << ".sqlite " << dir << "/shard-*.sqlite\"\n"
      << "fi\n"
      << "# --signal=B:INT@120 gives the engines two minutes to checkpoint before the time limit.\n"
      << "if [ -e \"$db\" ]; then\n"
      << "  " << shell_quote(bin) << " resume --db \"$db\" --threads \"$threads\" &\n"
      << "else\n"
      << "  " << shell_quote(bin) << " shard " << shell_quote(spec) << " --shards " << o->shards
      << " --index \"$SLURM_ARRAY_TASK_ID\" --db \"$db\" --threads \"$threads\" &\n"
      << "fi\n"
      << "pid=$!\n"
      << "trap 'kill -INT $pid' INT TERM\n"
      << "wait $pid; rc=$?\n"
      << "if [ $rc -gt 128 ]; then wait $pid; rc=$?; fi  # interrupted: let the engines checkpoint\n"
      << "exit $rc\n";
    if (o->out.empty()) {
      std::cout << s.str();
    } else {
      std::ofstream(o->out) << s.str();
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
