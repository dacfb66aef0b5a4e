// The results file opened for writing: campaigns, the run ledger (claim ... finish, checkpoints)
// and merging shard files, on top of everything a Reader reads. The only code that writes SQL.
// It knows nothing of the engine: it speaks in strings, numbers and blobs.
//
// Where it lives: opening in db/open.cpp, campaigns in db/campaigns.cpp, the run ledger in
// db/run_ledger.cpp, the read side in db/reader.cpp, merging in db/merge.cpp.
#pragma once
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "db/reader.hpp"

namespace pipeflow::db {

/// How Store::open treats the file.
struct OpenOptions {
  /// Create the file when it is missing (and the schema when the file is empty); without it a
  /// missing or empty file is refused.
  bool create = false;
};

/// Store derives from Reader because every writer also reads, on the same connection with the
/// same SQL (the scheduler lists runs before claiming them; analyze reads a run and stores its
/// derived scalars): a Store passes wherever a `const Reader&` is taken, and the read side is
/// written once. A Reader, in turn, has no way to write.
class Store : public Reader {
 public:
  /// Opens (with create, creates) the results file read-write: WAL, busy timeout, foreign keys;
  /// applies pending schema migrations, each in its own transaction. Refuses a file it could
  /// only read (permissions, read-only file system).
  static Store open(const std::string& path, OpenOptions options = {});

  // --- campaigns (db/campaigns.cpp)
  /// Registers a campaign (name unique; spec_json replaces an earlier spec of the same name) and
  /// its runs in one transaction: new runs are inserted as pending, existing ones (same run_id,
  /// possibly shared with other campaigns) are kept as they are; the campaign-run links are added.
  /// `axes` are the grid parameter paths (kept for `query`), and each run carries its grid values
  /// (path -> JSON value text) for the per-campaign result view.
  struct NewRun {
    std::string run_id;
    std::string params_json;
    std::map<std::string, std::string> grid_values;  ///< path -> JSON text, e.g. "0.2"
    std::int64_t position = -1;  ///< order in the campaign's grid (-1: the index in `runs`)
  };
  void register_campaign(const std::string& name, const std::string& spec_json,
                         const std::vector<std::string>& axes, const std::vector<NewRun>& runs);

  // --- the run ledger (db/run_ledger.cpp)
  // `attempts` counts the attempts that ended on their own: claim adds one, and the two ways an
  // attempt is cut short from outside give it back (release after Ctrl-C, requeue_running after
  // the process was killed). So a failed run has used `attempts` of its retries, however often it
  // was interrupted.
  /// pending -> running, attempts + 1, started_at = now. False if the run was not pending
  /// (another process took it).
  bool claim(const std::string& run_id);
  /// running -> pending after a clean interruption (Ctrl-C), the attempt given back.
  void release(const std::string& run_id);
  /// release with the state the run reached: its checkpoint stored (as save_checkpoint) and the
  /// run back to pending, in one transaction, so that a run never goes back to pending without
  /// the checkpoint it stopped at.
  void interrupt(const std::string& run_id, std::int64_t step, const std::vector<std::uint8_t>& blob);
  /// Every `running` run back to pending, the attempt given back: used by run and resume for
  /// runs left running by a process that was killed (see docs/schema.md).
  int requeue_running(const std::string& campaign = "");
  /// failed runs with attempts < max_attempts back to pending.
  int requeue_failed(int max_attempts, const std::string& campaign = "");
  /// running -> failed for good, in one statement: the error kept and attempts raised to at least
  /// `attempts` (the caller's max_attempts), so that no requeue_failed retries it, `status
  /// --all-final` counts it final and a merge takes the failure. For a run that kept killing its
  /// process (sweep/process_deaths.hpp). False if the run was not running.
  bool give_up(const std::string& run_id, const std::string& error, int attempts);
  /// Every failed run of `campaign` ("" for all) back to pending with no attempts used (`resume
  /// --retry-failed`: another full set of retries, e.g. after fixing what killed them).
  int retry_failed(const std::string& campaign = "");
  void set_progress(const std::string& run_id, double progress);
  /// In ONE transaction: scalar results, series, maps, state = done, finished_at, and the run's
  /// checkpoints deleted.
  void finish(const std::string& run_id, const RunResults& results);
  /// Sets (inserts or replaces) scalar results of a done run in one transaction, e.g. the
  /// derived values of `pipeflow analyze`; other results are left as they are. NaN is stored as
  /// NULL. Throws StoreError for an unknown run or one that is not done (nothing written).
  void put_scalars(const std::string& run_id, const std::map<std::string, double>& scalars);
  /// running -> failed with the error text kept (checkpoints kept for a retry).
  void fail(const std::string& run_id, const std::string& error);
  /// Stores a checkpoint (with a checksum of the blob) and keeps only the newest two.
  void save_checkpoint(const std::string& run_id, std::int64_t step, const std::vector<std::uint8_t>& blob);
  /// Newest checkpoint whose checksum verifies; a corrupt newer one is skipped (and reported
  /// through `warning` if given).
  std::optional<Checkpoint> latest_checkpoint(const std::string& run_id, std::string* warning = nullptr) const;

  // --- merging (db/merge.cpp)
  /// Merges another results file (e.g. a shard) into this one, in one transaction: campaigns,
  /// axes, runs and links that are missing are added; a run done in `source` but not here takes
  /// its state, results, series and maps from there; a run failed there with more attempts than
  /// here (and not done here) takes that failure (state, attempts, error); a new run that is
  /// pending or running there arrives pending and fresh; runs done here are never touched.
  /// Idempotent.
  struct MergeReport {
    std::int64_t runs_added = 0;      ///< run rows new to this file
    std::int64_t results_copied = 0;  ///< runs whose results came from `source`
  };
  MergeReport merge_from(const std::string& source);

 private:
  explicit Store(std::unique_ptr<Database> db);
};

}  // namespace pipeflow::db
