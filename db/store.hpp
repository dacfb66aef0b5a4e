// The results file: campaigns, runs, scalar results, time series, space-time maps and
// checkpoints in one SQLite database. The only code that writes SQL. It knows nothing of the
// engine: it speaks in strings, numbers and blobs.
#pragma once
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "db/error.hpp"  // StoreError

namespace pipeflow::db {

/// Run states. A run is `done` only together with its results (one transaction).
inline constexpr const char* kPending = "pending";
inline constexpr const char* kRunning = "running";
inline constexpr const char* kDone = "done";
inline constexpr const char* kFailed = "failed";

struct RunInfo {
  std::string run_id;
  std::string state;
  std::string params_json;      ///< canonical parameters (the full scene) as JSON
  int attempts = 0;
  std::string error;            ///< last error text ("" if none)
  std::string stop_reason;      ///< why a done run stopped: "duration", "converged", "jammed"
  double progress = 0;          ///< fraction of the run's steps done (running runs)
  double wall_seconds = 0;
  std::string engine_version;
  std::string started_at, finished_at;  ///< ISO 8601 UTC or ""
};

/// One named column of a time series (all columns of a run have the same length).
struct SeriesColumn {
  std::string name;
  std::vector<double> values;
};

/// A space-time map: rows x cols float32 values, row-major, with the axes' origins and steps.
struct SpaceTimeMap {
  std::string name;             ///< e.g. "density_s0"
  int rows = 0, cols = 0;       ///< rows = samples in time, cols = bins along z
  double t0 = 0, dt = 0;        ///< time of row 0 and row spacing [s]
  double z0 = 0, dz = 0;        ///< centre of column 0 and column spacing [m]
  std::vector<float> data;
};

struct RunResults {
  std::map<std::string, double> scalars;  ///< e.g. mass_flux_mean, mass_flux_stderr
  std::vector<SeriesColumn> series;
  std::vector<SpaceTimeMap> maps;
  std::string stop_reason;
  double wall_seconds = 0;
  std::string engine_version;
};

struct Checkpoint {
  std::int64_t step = 0;
  std::vector<std::uint8_t> blob;
};

struct StateCounts {
  std::string campaign;
  std::int64_t pending = 0, running = 0, done = 0, failed = 0;
};

/// Result of an arbitrary read-only query: column names and rows of values.
using Value = std::variant<std::nullptr_t, std::int64_t, double, std::string>;
struct Table {
  std::vector<std::string> columns;
  std::vector<std::vector<Value>> rows;
};

class Store {
 public:
  /// Opens (and with create = true, creates) the results file; WAL, busy timeout, foreign keys;
  /// applies pending schema migrations in one transaction. read_only opens without writing.
  static Store open(const std::string& path, bool create, bool read_only = false);
  Store(Store&&) noexcept;
  Store& operator=(Store&&) noexcept;
  ~Store();

  int schema_version() const;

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

  std::vector<std::string> campaigns() const;
  std::vector<std::string> campaign_axes(const std::string& campaign) const;
  std::optional<std::string> campaign_spec(const std::string& campaign) const;
  /// Runs of a campaign (all campaigns if empty), optionally only those in `state`.
  std::vector<RunInfo> runs(const std::string& campaign = "", const std::string& state = "") const;
  std::optional<RunInfo> run(const std::string& run_id) const;
  std::map<std::string, std::string> grid_values(const std::string& campaign, const std::string& run_id) const;

  /// pending -> running, attempts + 1, started_at = now. False if the run was not pending
  /// (another process took it).
  bool claim(const std::string& run_id);
  /// running -> pending after a clean interruption (Ctrl-C): the attempt is given back, so
  /// interruptions never use up a run's retries.
  void release(const std::string& run_id);
  /// Every `running` run back to pending (used by resume after a crash; see docs/schema.md).
  int requeue_running(const std::string& campaign = "");
  /// failed runs with attempts < max_attempts back to pending.
  int requeue_failed(int max_attempts, const std::string& campaign = "");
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

  std::vector<StateCounts> counts() const;
  std::map<std::string, double> scalars(const std::string& run_id) const;
  std::vector<SeriesColumn> series(const std::string& run_id) const;
  std::vector<SpaceTimeMap> maps(const std::string& run_id) const;

  /// Runs a read-only SQL statement (SELECT / WITH / PRAGMA) and returns its rows. Anything that
  /// could write or change the connection (sqlite3_stmt_readonly false, BEGIN, ATTACH, setting a
  /// pragma, several statements) is refused with StoreError. BLOBs come back as "<blob N bytes>".
  Table query(const std::string& sql) const;
  /// One row per run of a campaign: run_id, every grid parameter (named by its path), state,
  /// and every scalar result (one column per distinct result name).
  /// Grid values: numbers as double, strings as text, booleans as 0/1, objects/arrays as JSON
  /// text; results sorted by name, NULL where missing. Throws for an unknown campaign.
  Table campaign_table(const std::string& campaign) const;

  /// Merges another results file (e.g. a shard) into this one, in one transaction: campaigns,
  /// axes, runs and links that are missing are added; a run done in `source` but not here takes
  /// its state, results, series and maps from there; runs done here are never touched. Idempotent.
  struct MergeReport {
    std::int64_t runs_added = 0;      ///< run rows new to this file
    std::int64_t results_copied = 0;  ///< runs whose results came from `source`
  };
  MergeReport merge_from(const std::string& source);

  const std::string& path() const;

 private:
  struct Impl;
  explicit Store(Impl* impl);
  Impl* impl_;
};

}  // namespace pipeflow::db
