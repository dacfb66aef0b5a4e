// A run's life in the results file, written once for both ways of running a campaign: the local
// scheduler (sweep/scheduler.cpp, on its single writer thread) and rank 0 of the MPI mode
// (sweep/mpi_campaign.cpp) walk every run through the same steps here, and the queue's
// preparation (sweep/run_driver.hpp) and the poison-run rule (sweep/process_deaths.hpp) record
// their failures here too:
//
//   claim ─► checkpoint* ─► save             done, with its results (one transaction)
//                       ├─► interrupt        back to pending with its last checkpoint (Ctrl-C, a stop)
//                       ├─► release          back to pending untouched (a lost worker rank)
//                       └─► record_failure   failed, the error kept (retried up to max_attempts)
//
// Each step is one transaction of db::Store (db/run_ledger.cpp holds the SQL), and a run is
// recorded done only together with its results. The ledger also keeps the session's tally (the
// SchedulerReport: what each step ended as), the run budget that --max-runs leaves for the next
// round, and the one message for a results file that fails: after it, the ledger is `broken` and
// the callers stop their engines (what could not be written stays for `resume`).
#pragma once
#include <atomic>
#include <cstdint>
#include <exception>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "db/store.hpp"
#include "sweep/scheduler.hpp"

namespace pipeflow {

/// The one line on stderr for a run that failed on its own ("" for `where`: no rank named).
void report_run_failure(const std::string& run_id, const std::string& what, const std::string& where = "");

/// A claimed run: where it goes on from.
struct ClaimedRun {
  std::optional<db::Checkpoint> checkpoint;  ///< its newest valid checkpoint; none: from the start
};

/// The steps of a run's life on one results file. Not a lock: the caller keeps the steps of one
/// store on one thread at a time (the local writer thread, rank 0's main thread); `broken`,
/// `report` and `count` may be called from any thread.
class RunLedger {
 public:
  /// `db_path` is the file's name as the user gave it (for the resume hint).
  RunLedger(db::Store& store, std::string db_path);

  db::Store& store() { return store_; }
  const std::string& db_path() const { return db_path_; }

  // --- the steps. A StoreError propagates after a step that ends the run's attempt in this
  // session (claim, save, interrupt, record_failure) has been counted unsaved; the caller reports
  // it with store_failed.
  /// pending -> running, with its newest valid checkpoint (a corrupt newer one is warned about on
  /// stderr); nullopt when the run was not pending (another process took it): counted skipped.
  std::optional<ClaimedRun> claim(const std::string& run_id);
  /// A checkpoint on the cadence (the newest two are kept).
  void checkpoint(const std::string& run_id, std::int64_t step, const std::vector<std::uint8_t>& blob);
  /// The run's progress fraction; a failure is only a warning on stderr (never thrown).
  void progress(const std::string& run_id, double fraction);
  /// Results and state done in one transaction: counted done.
  void save(const std::string& run_id, const db::RunResults& results);
  /// Back to pending with the checkpoint it stopped at, the attempt given back: counted interrupted.
  void interrupt(const std::string& run_id, std::int64_t step, const std::vector<std::uint8_t>& blob);
  /// Back to pending untouched, the attempt given back (a run handed out that never ran here, or
  /// whose worker was lost): not counted, it goes back to a queue.
  void release(const std::string& run_id);
  /// The failure line on stderr (`where`: the rank, or ""), then running -> failed with the error
  /// kept: counted failed.
  void record_failure(const std::string& run_id, const std::string& what, const std::string& where = "");
  /// A pending run that cannot run at all (its parameters no longer parse): the failure line, then
  /// failed with the error kept, once: counted failed.
  void reject(const std::string& run_id, const std::string& what);
  /// A run that kept killing its process: failed for good (its attempts raised to `max_attempts`,
  /// Store::give_up), then the failure line: counted failed.
  void give_up(const std::string& run_id, const std::string& why, int max_attempts);

  // --- a results file that fails
  /// Reports a failed write once ("results database error", what to do next) and marks the ledger
  /// broken; later calls only keep it broken. The runs in hand are not at fault: none is marked
  /// failed for it.
  void store_failed(const std::string& run_id, const char* what, const std::exception& e);
  bool broken() const { return broken_.load(); }

  // --- the session's tally
  /// What the steps ended as so far (plus what `count` added).
  SchedulerReport report() const;
  /// Adds `n` to one field of the tally, for what ends outside a step (a run not started because
  /// the session stopped: skipped; runs a lost MPI job leaves pending: interrupted; a next round
  /// that could not be registered: unsaved).
  void count(long SchedulerReport::*field, long n = 1);
  /// The session's options for its next round: `session` with --max-runs less the runs this
  /// ledger has seen end (done or failed); nullopt once none is left (-1, no limit, stays -1).
  std::optional<SchedulerOptions> budget_for_next_round(const SchedulerOptions& session) const;

 private:
  /// Runs `write`; on a StoreError counts the run unsaved and rethrows, else counts `outcome`.
  template <class Write>
  void ending(long SchedulerReport::*outcome, Write&& write);

  db::Store& store_;
  const std::string db_path_;
  std::atomic<bool> broken_{false};
  mutable std::mutex tally_m_;
  SchedulerReport tally_;
};

}  // namespace pipeflow
