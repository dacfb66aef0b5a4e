// A results file opened for reading: what status, query, export and plot need. The handle is
// read-only by type: it has no method that writes, and its SQLite connection is opened read-only
// (so it works while a campaign writes the file, on a read-only file system too). db::Store
// (db/store.hpp) is the writable handle; it is a Reader as well.
#pragma once
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "db/error.hpp"    // StoreError, QueryRefused
#include "db/records.hpp"  // RunInfo, Table, ...

namespace pipeflow::db {

class Database;
class Store;

class Reader {
 public:
  /// Opens an existing results file read-only: no file is created, no migration applied (a file
  /// at an older schema version is refused: open it once with Store::open to migrate it).
  /// `snapshot`: no process writes the file while this reader lives (e.g. the merged file the
  /// shards of a round read, docs/cluster.md); a file whose -wal is absent or empty is then read
  /// as immutable: no -shm and no locks, so many hosts can read it on a network file system.
  static Reader open(const std::string& path, bool snapshot = false);

  Reader(Reader&&) noexcept;
  Reader& operator=(Reader&&) noexcept;
  ~Reader();
  // A Store is a Reader already (pass it as const Reader&). Moving one into a Reader would hide
  // a writable connection behind the read-only type, so that is not allowed.
  Reader(Store&&) = delete;
  Reader& operator=(Store&&) = delete;

  int schema_version() const;
  const std::string& path() const;

  // --- campaigns (db/campaigns.cpp)
  std::vector<std::string> campaigns() const;
  std::vector<std::string> campaign_axes(const std::string& campaign) const;
  std::optional<std::string> campaign_spec(const std::string& campaign) const;
  /// The runs and done runs of a campaign per value of an integer grid axis (e.g. the round of
  /// refinement), in increasing order of the value; empty when no run has the axis.
  std::vector<LevelCounts> runs_per_level(const std::string& campaign, const std::string& axis) const;

  // --- runs and their results (db/reader.cpp)
  /// Runs of a campaign (all campaigns if empty), optionally only those in `state`.
  std::vector<RunInfo> runs(const std::string& campaign = "", const std::string& state = "") const;
  std::optional<RunInfo> run(const std::string& run_id) const;
  std::vector<StateCounts> counts() const;
  std::map<std::string, double> scalars(const std::string& run_id) const;
  std::vector<SeriesColumn> series(const std::string& run_id) const;
  std::vector<SpaceTimeMap> maps(const std::string& run_id) const;

  /// Runs a read-only SQL statement (SELECT / WITH / EXPLAIN / a PRAGMA that reads) and returns
  /// its rows. Anything that could write or change the connection (sqlite3_stmt_readonly false,
  /// BEGIN, ATTACH, setting a pragma) or is not exactly one statement throws QueryRefused; any
  /// other problem (a syntax error, I/O, a locked or corrupt file) a plain StoreError. BLOBs
  /// come back as "<blob N bytes>".
  Table query(const std::string& sql) const;
  /// The `point_results` view (schema.md): one row per grid point and result, seeds folded.
  Table point_results() const;
  /// One row per run of a campaign: run_id, every grid parameter (named by its path), state,
  /// and every scalar result (one column per distinct result name).
  /// Grid values: numbers as double, strings as text, booleans as 0/1, objects/arrays as JSON
  /// text; results sorted by name, NULL where missing. Throws for an unknown campaign.
  Table campaign_table(const std::string& campaign) const;

 protected:
  explicit Reader(std::unique_ptr<Database> db);
  // The connection (db/sqlite.hpp), owned; held through a pointer so that this header does not
  // pull in sqlite3.h.
  Database& db() { return *db_; }
  const Database& db() const { return *db_; }

 private:
  std::unique_ptr<Database> db_;
};

}  // namespace pipeflow::db
