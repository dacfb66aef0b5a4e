// Merging another results file (a shard) into this one through ATTACH, in one transaction.
// Runs are matched by run_id; results are copied only for runs done there and not done here.
#include "db/schema.hpp"
#include "db/sqlite.hpp"
#include "db/store.hpp"

namespace pipeflow::db {

Store::MergeReport Store::merge_from(const std::string& source) {
  Database& db = this->db();
  const std::string where = db.path() + ": merge of " + source;
  {
    // The source must be a pipeflow results file with the same tables: the same schema version,
    // or one that differs only by views (read-only check).
    const Reader src = Reader::open(source);
    if (!same_tables(src.schema_version(), schema_version()))
      throw StoreError(where + ": schema version " + std::to_string(src.schema_version()) + " differs from " +
                       std::to_string(schema_version()) + "; open both with this pipeflow first");
  }
  MergeReport report;
  Statement attach(db, "ATTACH DATABASE ?1 AS src");
  attach.bind_text(1, source).run();
  try {
    Transaction tx(db);
    db.exec("CREATE TEMP TABLE IF NOT EXISTS pf_merge (run_id TEXT PRIMARY KEY)");
    db.exec("DELETE FROM pf_merge");
    // Runs done in the source and not done here (or absent here).
    db.exec("INSERT INTO pf_merge SELECT s.run_id FROM src.runs AS s LEFT JOIN main.runs AS m "
            "ON m.run_id = s.run_id WHERE s.state = 'done' AND (m.run_id IS NULL OR m.state <> 'done')");
    db.exec("INSERT INTO main.campaigns SELECT * FROM src.campaigns WHERE true ON CONFLICT (name) DO NOTHING");
    db.exec("INSERT OR IGNORE INTO main.campaign_axes SELECT * FROM src.campaign_axes");
    // A failed run keeps its state, attempts and error (so that a round of refinement or replicates
    // decided from this file counts it as final once its attempts are used, as the shard did); a
    // pending or running one arrives fresh, without another file's progress or checkpoints.
    db.exec("INSERT INTO main.runs (run_id, state, params_json, attempts, error, stop_reason, progress, wall_seconds, "
            "engine_version, created_at, started_at, finished_at) "
            "SELECT run_id, CASE WHEN state IN ('done', 'failed') THEN state ELSE 'pending' END, params_json, "
            "CASE WHEN state IN ('done', 'failed') THEN attempts ELSE 0 END, "
            "CASE WHEN state = 'failed' THEN error END, stop_reason, "
            "CASE WHEN state = 'done' THEN progress ELSE 0 END, wall_seconds, engine_version, created_at, "
            "started_at, finished_at FROM src.runs WHERE true ON CONFLICT (run_id) DO NOTHING");
    report.runs_added = static_cast<std::int64_t>(db.changes());
    // A run failed there with more attempts than it has here (pending: none), and not done here,
    // takes that failure.
    db.exec("UPDATE main.runs SET (state, attempts, error) = (SELECT 'failed', s.attempts, s.error FROM src.runs AS s "
            "WHERE s.run_id = main.runs.run_id) WHERE state IN ('pending', 'failed') AND EXISTS (SELECT 1 FROM src.runs "
            "AS s WHERE s.run_id = main.runs.run_id AND s.state = 'failed' AND s.attempts > main.runs.attempts)");
    db.exec("UPDATE main.runs SET (state, attempts, error, stop_reason, progress, wall_seconds, engine_version, "
            "started_at, finished_at) = (SELECT 'done', s.attempts, NULL, s.stop_reason, s.progress, s.wall_seconds, "
            "s.engine_version, s.started_at, s.finished_at FROM src.runs AS s WHERE s.run_id = main.runs.run_id) "
            "WHERE run_id IN (SELECT run_id FROM pf_merge)");
    for (const char* table : {"results", "series", "maps", "checkpoints"})
      db.exec(std::string("DELETE FROM main.") + table + " WHERE run_id IN (SELECT run_id FROM pf_merge)");
    db.exec("INSERT INTO main.results SELECT * FROM src.results WHERE run_id IN (SELECT run_id FROM pf_merge)");
    db.exec("INSERT INTO main.series SELECT * FROM src.series WHERE run_id IN (SELECT run_id FROM pf_merge)");
    db.exec("INSERT INTO main.maps SELECT * FROM src.maps WHERE run_id IN (SELECT run_id FROM pf_merge)");
    db.exec("INSERT OR IGNORE INTO main.campaign_runs SELECT * FROM src.campaign_runs");
    Statement count(db, "SELECT count(*) FROM pf_merge");
    count.step();
    report.results_copied = count.column_int64(0);
    tx.commit();
  } catch (...) {
    db.exec("DETACH DATABASE src");
    throw;
  }
  db.exec("DETACH DATABASE src");
  return report;
}

}  // namespace pipeflow::db
