// Runs a campaign's unfinished runs on a TBB pool of engines with a single writer thread that
// owns the results database. Checkpoints on a wall-clock cadence, stops cleanly on Ctrl-C.
#pragma once
#include <memory>
#include <string>

#include "db/store.hpp"

namespace pipeflow {

struct SchedulerOptions {
  int threads = 0;                ///< engines at once (0: all cores)
  long max_runs = -1;             ///< run at most this many (-1: all)
  double checkpoint_every = 60;   ///< wall seconds between a run's checkpoints
  int max_attempts = 3;           ///< a failed run is retried until it has this many attempts
  int death_limit = 3;            ///< process deaths in a row while a run runs before it is failed (process_deaths.hpp)
  bool live = false;              ///< live progress line (a terminal) instead of log lines
  double log_every = 10;          ///< seconds between log lines when not live
  double worker_timeout = 60;     ///< MPI mode: a worker rank silent this long [s] is taken for dead
  /// Where runs whose scene asks for snapshots (output.vtk_every) write them: run_campaign sets
  /// it beside the results file (snapshot_dir); empty: no snapshots.
  std::string snapshot_db;
};

struct SchedulerReport {
  long done = 0;         ///< finished and stored
  long failed = 0;       ///< failed on their own (the error is stored; retried up to max_attempts)
  long interrupted = 0;  ///< checkpointed and back to pending (Ctrl-C, a lost worker rank)
  long skipped = 0;      ///< not started (another process had it, or the campaign stopped first)
  long unsaved = 0;      ///< the results database failed while writing their state: left for resume
};

/// Whether a run's state can no longer change: done, or failed with its `max_attempts` used
/// (anything else is run, or retried, by the next session).
inline bool run_is_final(const db::RunInfo& r, int max_attempts) {
  return r.state == db::kDone || (r.state == db::kFailed && r.attempts >= max_attempts);
}

class RunLedger;  // sweep/run_ledger.hpp

/// Runs every pending run of `campaign` (all campaigns when empty) in the database at `db_path`
/// (failed runs with attempts left and stale `running` runs are requeued first). The caller must
/// hold the database's run lock (see RunLock).
SchedulerReport run_campaign(const std::string& db_path, const std::string& campaign,
                             const SchedulerOptions& options);
/// The same on the ledger of an open results file, which keeps the tally (one session's rounds
/// share one ledger: sweep/campaign_rounds.hpp).
void run_campaign(RunLedger& ledger, const std::string& campaign, const SchedulerOptions& options);

/// An exclusive advisory lock (flock on DB.lock): one `run`/`resume` process per database at a
/// time; released automatically when the process ends, however it ends.
class RunLock {
 public:
  explicit RunLock(const std::string& db_path);  ///< throws std::runtime_error naming the holder
  ~RunLock();
  RunLock(const RunLock&) = delete;
  RunLock& operator=(const RunLock&) = delete;

 private:
  int fd_ = -1;
};

/// What a `run` or `resume` session works on, locally or as rank 0 of an MPI job: a results file
/// whose run lock it holds, and a campaign ("" for all).
struct SessionTarget {
  std::string db_path;
  std::string campaign;
  std::shared_ptr<RunLock> lock;
};

/// Installs the SIGINT/SIGTERM handlers: the first asks running engines to checkpoint and stop,
/// the second exits at once (nothing is lost beyond the last checkpoint).
void install_stop_handlers();
bool stop_requested();
/// Forgets earlier Ctrl-Cs, so that a process can run a campaign again after one stopped (the
/// Python module: pipeflow.run after a KeyboardInterrupt).
void clear_stop_requests();

}  // namespace pipeflow
