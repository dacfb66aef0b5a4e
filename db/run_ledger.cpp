// The run ledger's SQL: a run's way from pending through running to done or failed (claim,
// release, interrupt, requeue, progress, finish, fail), the derived scalars of done runs, and the
// checkpoints of unfinished ones. See the lifecycle in docs/schema.md.
#include <cstdio>

#include "db/codec.hpp"
#include "db/sql_now.hpp"
#include "db/sqlite.hpp"
#include "db/store.hpp"

namespace pipeflow::db {
namespace {

/// The run's state, or nullopt if there is no such run.
std::optional<std::string> state_of(const Database& db, const std::string& run_id) {
  Statement st(db, "SELECT state FROM runs WHERE run_id = ?1");
  st.bind_text(1, run_id);
  if (!st.step()) return std::nullopt;
  return st.column_text(0);
}

[[noreturn]] void no_run(const Database& db, std::string_view operation, const std::string& run_id) {
  throw StoreError(db.path() + ": " + std::string(operation) + " failed: no run '" + run_id + "'");
}

/// running -> pending, the attempt given back (an interruption is not a failed attempt).
void give_back(Database& db, const std::string& run_id) {
  Statement st(db,
               "UPDATE runs SET state = 'pending', attempts = max(attempts - 1, 0) "
               "WHERE run_id = ?1 AND state = 'running'");
  st.bind_text(1, run_id).run();
}

/// A checkpoint with its checksum, the newest two of the run kept; inside the caller's transaction.
void put_checkpoint(Database& db, const std::string& run_id, std::int64_t step, const std::vector<std::uint8_t>& blob) {
  const std::uint32_t checksum = crc32(blob.data(), blob.size());
  // A re-save of the same step replaces it and counts as the newest.
  Statement same(db, "DELETE FROM checkpoints WHERE run_id = ?1 AND step = ?2");
  same.bind_text(1, run_id).bind_int64(2, step).run();
  Statement insert(db,
                   "INSERT INTO checkpoints (run_id, step, created_at, checksum, data) "
                   "VALUES (?1, ?2, " PF_NOW ", ?3, ?4)");
  insert.bind_text(1, run_id)
      .bind_int64(2, step)
      .bind_int64(3, static_cast<std::int64_t>(checksum))
      .bind_blob(4, blob.data(), blob.size())
      .run();
  Statement prune(db,
                  "DELETE FROM checkpoints WHERE run_id = ?1 AND id NOT IN "
                  "(SELECT id FROM checkpoints WHERE run_id = ?1 ORDER BY id DESC LIMIT 2)");
  prune.bind_text(1, run_id).run();
}

std::string hex32(std::uint32_t v) {
  char buffer[16];
  std::snprintf(buffer, sizeof buffer, "0x%08x", v);
  return buffer;
}

}  // namespace

// ------------------------------------------------------------------------------ run lifecycle

bool Store::claim(const std::string& run_id) {
  Statement st(db(),
               "UPDATE runs SET state = 'running', attempts = attempts + 1, started_at = " PF_NOW
               ", finished_at = NULL WHERE run_id = ?1 AND state = 'pending'");
  st.bind_text(1, run_id).run();
  if (db().changes() == 1) return true;
  if (!state_of(db(), run_id)) no_run(db(), "claim", run_id);
  return false;
}

void Store::release(const std::string& run_id) { give_back(db(), run_id); }

void Store::interrupt(const std::string& run_id, std::int64_t step, const std::vector<std::uint8_t>& blob) {
  Transaction tx(db());
  put_checkpoint(db(), run_id, step, blob);
  give_back(db(), run_id);
  tx.commit();
}

int Store::requeue_running(const std::string& campaign) {
  // A run still `running` here was cut short by a killed process, not by itself: like release,
  // give its attempt back, or a run killed three times would never be retried after one failure.
  Statement st(db(),
               "UPDATE runs SET state = 'pending', attempts = max(attempts - 1, 0) "
               "WHERE state = 'running' AND (?1 = '' OR run_id IN "
               "(SELECT run_id FROM campaign_runs WHERE campaign = ?1))");
  st.bind_text(1, campaign).run();
  return static_cast<int>(db().changes());
}

int Store::requeue_failed(int max_attempts, const std::string& campaign) {
  Statement st(db(),
               "UPDATE runs SET state = 'pending' WHERE state = 'failed' AND attempts < ?2 AND "
               "(?1 = '' OR run_id IN (SELECT run_id FROM campaign_runs WHERE campaign = ?1))");
  st.bind_text(1, campaign).bind_int64(2, max_attempts).run();
  return static_cast<int>(db().changes());
}

bool Store::give_up(const std::string& run_id, const std::string& error, int attempts) {
  Statement st(db(),
               "UPDATE runs SET state = 'failed', error = ?2, attempts = max(attempts, ?3), finished_at = " PF_NOW
               " WHERE run_id = ?1 AND state = 'running'");
  st.bind_text(1, run_id).bind_text(2, error).bind_int64(3, attempts).run();
  if (db().changes() == 1) return true;
  if (!state_of(db(), run_id)) no_run(db(), "give_up", run_id);
  return false;
}

int Store::retry_failed(const std::string& campaign) {
  Statement st(db(),
               "UPDATE runs SET state = 'pending', attempts = 0 WHERE state = 'failed' AND "
               "(?1 = '' OR run_id IN (SELECT run_id FROM campaign_runs WHERE campaign = ?1))");
  st.bind_text(1, campaign).run();
  return static_cast<int>(db().changes());
}

void Store::set_progress(const std::string& run_id, double progress) {
  if (!(progress >= 0)) progress = 0;  // also NaN
  if (progress > 1) progress = 1;
  Statement st(db(), "UPDATE runs SET progress = ?2 WHERE run_id = ?1 AND state = 'running'");
  st.bind_text(1, run_id).bind_double(2, progress).run();
  if (db().changes() == 0 && !state_of(db(), run_id)) no_run(db(), "set_progress", run_id);
}

void Store::finish(const std::string& run_id, const RunResults& results) {
  Database& db = this->db();
  const std::string where = db.path() + ": finish of run '" + run_id + "'";
  // Checks that need no database, before taking the write lock.
  for (const auto& column : results.series)
    if (column.values.size() != results.series.front().values.size())
      throw StoreError(where + " failed: series '" + column.name + "' has " +
                       std::to_string(column.values.size()) + " values, '" +
                       results.series.front().name + "' has " +
                       std::to_string(results.series.front().values.size()) +
                       " (all columns of a run have the same length)");
  for (const auto& map : results.maps)
    if (map.rows < 0 || map.cols < 0 ||
        map.data.size() != static_cast<std::size_t>(map.rows) * static_cast<std::size_t>(map.cols))
      throw StoreError(where + " failed: map '" + map.name + "' is " + std::to_string(map.rows) +
                       " x " + std::to_string(map.cols) + " but has " +
                       std::to_string(map.data.size()) + " values");

  Transaction tx(db);
  const auto state = state_of(db, run_id);
  if (!state) no_run(db, "finish", run_id);
  if (*state != kRunning) throw StoreError(where + " failed: the run is " + *state + ", not running");
  try {
    // Leftovers of an earlier finish (only if a done run was set back by hand).
    for (const char* table : {"results", "series", "maps"}) {
      Statement clear(db, std::string("DELETE FROM ") + table + " WHERE run_id = ?1");
      clear.bind_text(1, run_id).run();
    }
    Statement scalar(db, "INSERT INTO results (run_id, name, value) VALUES (?1, ?2, ?3)");
    for (const auto& [name, value] : results.scalars)
      scalar.bind_text(1, run_id).bind_text(2, name).bind_double(3, value).run();

    Statement series(db,
                     "INSERT INTO series (run_id, name, position, length, data) "
                     "VALUES (?1, ?2, ?3, ?4, ?5)");
    for (std::size_t i = 0; i < results.series.size(); ++i) {
      const auto& column = results.series[i];
      const auto blob = encode_f64le(column.values);
      series.bind_text(1, run_id)
          .bind_text(2, column.name)
          .bind_int64(3, static_cast<std::int64_t>(i))
          .bind_int64(4, static_cast<std::int64_t>(column.values.size()))
          .bind_blob(5, blob.data(), blob.size())
          .run();
    }

    Statement map(db,
                  "INSERT INTO maps (run_id, name, rows, cols, t0, dt, z0, dz, data) "
                  "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9)");
    for (const auto& m : results.maps) {
      const auto blob = encode_f32le(m.data);
      map.bind_text(1, run_id)
          .bind_text(2, m.name)
          .bind_int64(3, m.rows)
          .bind_int64(4, m.cols)
          .bind_double(5, m.t0)
          .bind_double(6, m.dt)
          .bind_double(7, m.z0)
          .bind_double(8, m.dz)
          .bind_blob(9, blob.data(), blob.size())
          .run();
    }

    Statement done(db,
                   "UPDATE runs SET state = 'done', progress = 1, error = NULL, stop_reason = ?2, "
                   "wall_seconds = ?3, engine_version = ?4, finished_at = " PF_NOW " WHERE run_id = ?1");
    done.bind_text(1, run_id)
        .bind_text(2, results.stop_reason)
        .bind_double(3, results.wall_seconds)
        .bind_text(4, results.engine_version)
        .run();
    Statement checkpoints(db, "DELETE FROM checkpoints WHERE run_id = ?1");
    checkpoints.bind_text(1, run_id).run();
    tx.commit();
  } catch (const StoreError& e) {
    throw StoreError(std::string(e.what()) + " (in finish of run '" + run_id +
                     "'; nothing was written)");
  }
}

void Store::put_scalars(const std::string& run_id, const std::map<std::string, double>& scalars) {
  Database& db = this->db();
  Transaction tx(db);
  const auto state = state_of(db, run_id);
  if (!state) no_run(db, "put_scalars", run_id);
  if (*state != kDone)
    throw StoreError(db.path() + ": put_scalars of run '" + run_id + "' failed: the run is " + *state +
                     ", not done");
  Statement st(db, "INSERT OR REPLACE INTO results (run_id, name, value) VALUES (?1, ?2, ?3)");
  for (const auto& [name, value] : scalars) st.bind_text(1, run_id).bind_text(2, name).bind_double(3, value).run();
  tx.commit();
}

void Store::fail(const std::string& run_id, const std::string& error) {
  Statement st(db(),
               "UPDATE runs SET state = 'failed', error = ?2, finished_at = " PF_NOW
               " WHERE run_id = ?1 AND state = 'running'");
  st.bind_text(1, run_id).bind_text(2, error).run();
  if (db().changes() == 1) return;
  const auto state = state_of(db(), run_id);
  if (!state) no_run(db(), "fail", run_id);
  throw StoreError(path() + ": fail of run '" + run_id + "' failed: the run is " + *state +
                   ", not running");
}

// -------------------------------------------------------------------------------- checkpoints

void Store::save_checkpoint(const std::string& run_id, std::int64_t step,
                            const std::vector<std::uint8_t>& blob) {
  Transaction tx(db());
  put_checkpoint(db(), run_id, step, blob);
  tx.commit();
}

std::optional<Checkpoint> Store::latest_checkpoint(const std::string& run_id, std::string* warning) const {
  if (warning) warning->clear();
  Statement st(db(), "SELECT step, checksum, data FROM checkpoints WHERE run_id = ?1 ORDER BY id DESC");
  st.bind_text(1, run_id);
  std::string notes;
  while (st.step()) {
    Checkpoint cp;
    cp.step = st.column_int64(0);
    const auto stored = st.column_int64(1);
    cp.blob = st.column_blob(2);
    const std::uint32_t computed = crc32(cp.blob.data(), cp.blob.size());
    if (stored == static_cast<std::int64_t>(computed)) {
      if (warning && !notes.empty()) *warning = notes + "; using the checkpoint at step " + std::to_string(cp.step);
      return cp;
    }
    if (!notes.empty()) notes += "; ";
    notes += path() + ": checkpoint of run '" + run_id + "' at step " + std::to_string(cp.step) +
             " is corrupt (CRC-32 stored " +
             hex32(static_cast<std::uint32_t>(stored & 0xFFFFFFFF)) + ", computed " + hex32(computed) + ")";
  }
  if (warning && !notes.empty()) *warning = notes + "; no valid checkpoint left";
  return std::nullopt;
}

}  // namespace pipeflow::db
