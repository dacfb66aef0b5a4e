#include "db/schema.hpp"

#include <algorithm>

namespace pipeflow::db {
namespace {

// Version 1: the initial schema. Timestamps are ISO 8601 UTC text written by the store
// (strftime('%Y-%m-%dT%H:%M:%fZ', 'now')); NULL in a REAL column means "not a number / unknown".
constexpr const char* kSchemaV1 = R"sql(
CREATE TABLE campaigns (
  name        TEXT NOT NULL PRIMARY KEY CHECK (name <> ''),
  spec_json   TEXT NOT NULL CHECK (json_valid(spec_json)),
  created_at  TEXT NOT NULL,
  updated_at  TEXT NOT NULL
);

CREATE TABLE campaign_axes (
  campaign  TEXT NOT NULL REFERENCES campaigns(name) ON DELETE CASCADE,
  position  INTEGER NOT NULL CHECK (position >= 0),
  path      TEXT NOT NULL CHECK (path <> ''),
  PRIMARY KEY (campaign, position),
  UNIQUE (campaign, path)
) WITHOUT ROWID;

CREATE TABLE runs (
  run_id          TEXT NOT NULL PRIMARY KEY CHECK (run_id <> ''),
  state           TEXT NOT NULL DEFAULT 'pending'
                  CHECK (state IN ('pending', 'running', 'done', 'failed')),
  params_json     TEXT NOT NULL CHECK (json_valid(params_json)),
  attempts        INTEGER NOT NULL DEFAULT 0 CHECK (attempts >= 0),
  error           TEXT,
  stop_reason     TEXT,
  progress        REAL NOT NULL DEFAULT 0 CHECK (progress >= 0 AND progress <= 1),
  wall_seconds    REAL,
  engine_version  TEXT,
  created_at      TEXT NOT NULL,
  started_at      TEXT,
  finished_at     TEXT
);
CREATE INDEX runs_by_state ON runs(state);

CREATE TABLE campaign_runs (
  campaign   TEXT NOT NULL REFERENCES campaigns(name) ON DELETE CASCADE,
  run_id     TEXT NOT NULL REFERENCES runs(run_id) ON DELETE CASCADE,
  position   INTEGER NOT NULL CHECK (position >= 0),
  grid_json  TEXT NOT NULL DEFAULT '{}'
             CHECK (json_valid(grid_json) AND json_type(grid_json) = 'object'),
  PRIMARY KEY (campaign, run_id)
) WITHOUT ROWID;
CREATE INDEX campaign_runs_by_run ON campaign_runs(run_id);

CREATE TABLE results (
  run_id  TEXT NOT NULL REFERENCES runs(run_id) ON DELETE CASCADE,
  name    TEXT NOT NULL CHECK (name <> ''),
  value   REAL,
  PRIMARY KEY (run_id, name)
) WITHOUT ROWID;

CREATE TABLE series (
  run_id    TEXT NOT NULL REFERENCES runs(run_id) ON DELETE CASCADE,
  name      TEXT NOT NULL CHECK (name <> ''),
  position  INTEGER NOT NULL CHECK (position >= 0),
  length    INTEGER NOT NULL CHECK (length >= 0),
  data      BLOB NOT NULL CHECK (length(data) = 8 * length),
  PRIMARY KEY (run_id, name),
  UNIQUE (run_id, position)
);

CREATE TABLE maps (
  run_id  TEXT NOT NULL REFERENCES runs(run_id) ON DELETE CASCADE,
  name    TEXT NOT NULL CHECK (name <> ''),
  rows    INTEGER NOT NULL CHECK (rows >= 0),
  cols    INTEGER NOT NULL CHECK (cols >= 0),
  t0      REAL,
  dt      REAL,
  z0      REAL,
  dz      REAL,
  data    BLOB NOT NULL CHECK (length(data) = 4 * rows * cols),
  PRIMARY KEY (run_id, name)
);

CREATE TABLE checkpoints (
  id          INTEGER PRIMARY KEY,
  run_id      TEXT NOT NULL REFERENCES runs(run_id) ON DELETE CASCADE,
  step        INTEGER NOT NULL CHECK (step >= 0),
  created_at  TEXT NOT NULL,
  checksum    INTEGER NOT NULL CHECK (checksum BETWEEN 0 AND 4294967295),
  data        BLOB NOT NULL,
  UNIQUE (run_id, step)
);

CREATE VIEW run_results AS
  SELECT r.run_id, r.state, res.name, res.value
  FROM runs AS r JOIN results AS res ON res.run_id = r.run_id;

CREATE VIEW campaign_results AS
  SELECT cr.campaign, cr.run_id, r.state, res.name, res.value
  FROM campaign_runs AS cr
  JOIN runs AS r ON r.run_id = cr.run_id
  JOIN results AS res ON res.run_id = cr.run_id;

CREATE VIEW campaign_grid AS
  SELECT cr.campaign, cr.run_id, g.key AS path, g.value AS value
  FROM campaign_runs AS cr, json_each(cr.grid_json) AS g;

CREATE VIEW campaign_status AS
  SELECT cr.campaign, r.state, count(*) AS count
  FROM campaign_runs AS cr JOIN runs AS r ON r.run_id = cr.run_id
  GROUP BY cr.campaign, r.state;

CREATE VIEW checkpoint_info AS
  SELECT run_id, step, created_at, length(data) AS bytes, checksum
  FROM checkpoints;
)sql";

// Version 2: point_results, each numeric result of a campaign's done runs folded over the seeds
// of a point (its grid values without initial.seed): mean, seed-to-seed standard error
// s / sqrt(n) with s the sample standard deviation (two passes: no cancellation), n. The regime
// is a category (its mean is not a regime) and is left out; `query --aggregate` gives its mode.
// (sqrt needs SQLite's math functions, built into Debian's libsqlite3.)
constexpr const char* kPointResultsBody = R"sql(VIEW point_results AS
  WITH v AS (
    SELECT cr.campaign AS campaign, json_remove(cr.grid_json, '$."initial.seed"') AS point,
           res.name AS name, res.value AS value
    FROM campaign_runs AS cr
    JOIN runs AS r ON r.run_id = cr.run_id AND r.state = 'done'
    JOIN results AS res ON res.run_id = cr.run_id
    WHERE res.name <> 'regime' AND res.value IS NOT NULL),
  m AS (SELECT campaign, point, name, avg(value) AS mean, count(*) AS n FROM v GROUP BY campaign, point, name)
  SELECT m.campaign, m.point, m.name, m.mean,
         CASE WHEN m.n > 1 THEN sqrt(sum((v.value - m.mean) * (v.value - m.mean)) / (m.n - 1) / m.n) END AS stderr,
         m.n
  FROM m JOIN v ON v.campaign = m.campaign AND v.point = m.point AND v.name = m.name
  GROUP BY m.campaign, m.point, m.name;
)sql";

}  // namespace

const std::vector<Migration>& migrations() {
  static const std::vector<Migration> list = {
      {1, "initial schema",
       std::string(kSchemaV1) + "PRAGMA application_id = " + std::to_string(kApplicationId) + ";\n"},
      {2, "point_results: results over the seeds of a point", std::string("CREATE ") + kPointResultsBody,
       std::string("CREATE TEMP ") + kPointResultsBody},
  };
  return list;
}

int latest_schema_version() { return migrations().empty() ? 0 : migrations().back().version; }

bool same_tables(int a, int b) {
  if (std::max(a, b) > latest_schema_version() || std::min(a, b) < 1) return false;
  for (const auto& m : migrations())
    if (m.version > std::min(a, b) && m.version <= std::max(a, b) && m.reader_sql.empty()) return false;
  return true;
}

int user_version(const Database& db) {
  Statement version(db, "PRAGMA user_version");
  if (!version.step()) db.raise("PRAGMA user_version");
  return static_cast<int>(version.column_int64(0));
}

int apply_migrations(Database& db, const std::vector<Migration>& list) {
  const int newest = list.empty() ? 0 : list.back().version;
  int version = user_version(db);
  if (version > newest)
    throw StoreError(db.path() + ": the file has schema version " + std::to_string(version) +
                     ", newer than this build of pipeflow understands (up to " +
                     std::to_string(newest) + "); open it with a newer pipeflow");
  int applied = 0;
  for (const auto& migration : list) {
    if (migration.version <= version) continue;
    Transaction tx(db);
    version = user_version(db);  // another process may have migrated while we waited
    if (migration.version <= version) continue;  // tx rolls back: nothing was done
    if (migration.version != version + 1)
      throw StoreError(db.path() + ": no migration from schema version " + std::to_string(version) +
                       " to " + std::to_string(migration.version));
    try {
      db.exec(migration.sql);
      db.exec("PRAGMA user_version = " + std::to_string(migration.version));
      tx.commit();
    } catch (const StoreError& e) {
      throw StoreError("migration to schema version " + std::to_string(migration.version) + " (" +
                       migration.description + ") failed, file left at version " +
                       std::to_string(version) + ": " + e.what());
    }
    version = migration.version;
    ++applied;
  }
  return applied;
}

}  // namespace pipeflow::db
