// What several commands repeat, written once: opening a results file with one error message,
// resolving --campaign, loading a finished run, writing an output file, and the closing summary of a campaign's session.
#pragma once
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "db/store.hpp"
#include "engine/scene.hpp"
#include "sweep/results_file.hpp"  // create_results, lock_results
#include "sweep/scheduler.hpp"
#include "sweep/text_file.hpp"

namespace pipeflow {

/// An existing results file for reading (status, query, export, plot, plan): InputError naming
/// `option` = path when there is no such file.
db::Reader open_results_to_read(const std::string& path, const std::string& option = "--db", bool snapshot = false);
/// An existing results file for writing (analyze, resume): the same error when it is missing.
db::Store open_results_to_write(const std::string& path, const std::string& option = "--db");
/// A done run of the file with its scene, scalars and (with_maps) space-time maps; InputError
/// naming `option` when the run is unknown or not done.
struct StoredRun {
  db::RunInfo info;
  Scene scene;
  std::map<std::string, double> scalars;
  std::vector<db::SpaceTimeMap> maps;
};
StoredRun load_done_run(const db::Reader& store, const std::string& id, const std::string& db_path,
                        bool with_maps = true, const std::string& option = "--run");

/// `text` written whole to `path` (sweep/text_file.hpp), or an InputError naming `option` = path
/// with the reason (a missing folder, a full disk, no permission).
void write_output_file(const std::string& option, const std::string& path, const std::string& text);

/// pipeflow's exit codes besides 0 (docs/campaigns.md, docs/cluster.md): a failure (a run failed,
/// the results file failed, a check of `status` missed), bad input (nothing written), and
/// interrupted: 128 + SIGINT, the code a shell gives a process that Ctrl-C stopped.
inline constexpr int kExitFailed = 1, kExitBadInput = 2, kExitInterrupted = 130;

/// The closing lines of `run`, `resume` and `shard` (what happened to each run of this session,
/// and how to continue) and their exit code: 0 all done, kExitFailed when some runs failed or the
/// results file failed (those runs are left for resume), kExitInterrupted (Ctrl-C).
int finish_report(const SchedulerReport& r, const std::string& db_path);

}  // namespace pipeflow
