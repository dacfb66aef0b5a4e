#include "db/store.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <string_view>
#include <unordered_map>
#include <utility>

#include <unistd.h>  // access

#include "db/codec.hpp"
#include "db/schema.hpp"
#include "db/sqlite.hpp"

namespace pipeflow::db {
namespace {

using nlohmann::json;

/// ISO 8601 UTC with milliseconds, evaluated by SQLite: 2025-01-31T12:34:56.789Z.
#define PF_NOW "strftime('%Y-%m-%dT%H:%M:%fZ', 'now')"

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

bool is_state(std::string_view s) { return s == kPending || s == kRunning || s == kDone || s == kFailed; }

/// A REAL column, NULL read back as NaN.
double real_or_nan(const Statement& st, int column) {
  return st.column_is_null(column) ? kNaN : st.column_double(column);
}

std::string hex32(std::uint32_t v) {
  char buffer[16];
  std::snprintf(buffer, sizeof buffer, "0x%08x", v);
  return buffer;
}

// Grid values: path -> JSON text in the API, one JSON object per campaign-run link in the file.
std::string grid_object(const std::map<std::string, std::string>& values, const std::string& where) {
  json object = json::object();
  for (const auto& [path, text] : values) {
    try {
      object[path] = json::parse(text);
    } catch (const json::exception& e) {
      throw StoreError(where + ": grid value of '" + path + "' is not JSON (" + text + "): " + e.what());
    }
  }
  return object.dump();
}

json parse_grid(const std::string& text, const std::string& where) {
  try {
    return json::parse(text);
  } catch (const json::exception& e) {
    throw StoreError(where + ": stored grid_json is not JSON: " + e.what());
  }
}

/// campaign_table cell of one grid value: numbers as double, strings as text, booleans as 0/1,
/// null as NULL, objects and arrays as their JSON text.
Value grid_cell(const json& v) {
  if (v.is_number()) return v.get<double>();
  if (v.is_string()) return v.get<std::string>();
  if (v.is_boolean()) return static_cast<std::int64_t>(v.get<bool>() ? 1 : 0);
  if (v.is_null()) return nullptr;
  return v.dump();
}

Value column_value(const Statement& st, int column) {
  switch (st.column_type(column)) {
    case SQLITE_INTEGER: return st.column_int64(column);
    case SQLITE_FLOAT: return st.column_double(column);
    case SQLITE_TEXT: return st.column_text(column);
    case SQLITE_BLOB:
      return "<blob " + std::to_string(sqlite3_column_bytes(st.handle(), column)) + " bytes>";
    default: return nullptr;
  }
}

// `query` runs under this authorizer: reading only. It closes what sqlite3_stmt_readonly lets
// through (BEGIN/COMMIT/SAVEPOINT, ATTACH/DETACH, PRAGMAs that change connection settings).
int read_only_authorizer(void*, int action, const char* arg1, const char* arg2, const char*,
                         const char*) {
  switch (action) {
    case SQLITE_SELECT:
    case SQLITE_READ:
    case SQLITE_FUNCTION:
    case SQLITE_RECURSIVE:
      return SQLITE_OK;
    case SQLITE_PRAGMA: {
      std::string name = arg1 ? arg1 : "";
      std::transform(name.begin(), name.end(), name.begin(),
                     [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
      // Introspection pragmas that take an argument but change nothing.
      static const std::set<std::string> with_argument = {
          "table_info", "table_xinfo", "table_list", "index_list", "index_info", "index_xinfo",
          "foreign_key_list", "foreign_key_check", "integrity_check", "quick_check"};
      // Pragmas that act even without an argument.
      static const std::set<std::string> actions = {"optimize", "wal_checkpoint",
                                                    "incremental_vacuum", "shrink_memory"};
      if (arg2 == nullptr) return actions.count(name) ? SQLITE_DENY : SQLITE_OK;
      return with_argument.count(name) ? SQLITE_OK : SQLITE_DENY;
    }
    default:
      return SQLITE_DENY;
  }
}

constexpr const char* kRunColumns =
    "r.run_id, r.state, r.params_json, r.attempts, r.error, r.stop_reason, r.progress, "
    "r.wall_seconds, r.engine_version, r.started_at, r.finished_at";

RunInfo read_run(const Statement& st) {
  RunInfo info;
  info.run_id = st.column_text(0);
  info.state = st.column_text(1);
  info.params_json = st.column_text(2);
  info.attempts = static_cast<int>(st.column_int64(3));
  info.error = st.column_text(4);
  info.stop_reason = st.column_text(5);
  info.progress = st.column_double(6);
  info.wall_seconds = st.column_is_null(7) ? 0.0 : st.column_double(7);
  info.engine_version = st.column_text(8);
  info.started_at = st.column_text(9);
  info.finished_at = st.column_text(10);
  return info;
}

}  // namespace

struct Store::Impl {
  Database db;
  bool read_only;

  void require_writable(std::string_view operation) const {
    if (read_only)
      throw StoreError(db.path() + ": " + std::string(operation) +
                       " is not possible: the results file is open read-only");
  }

  /// The run's state, or nullopt if there is no such run.
  std::optional<std::string> state_of(const std::string& run_id) const {
    Statement st(db, "SELECT state FROM runs WHERE run_id = ?1");
    st.bind_text(1, run_id);
    if (!st.step()) return std::nullopt;
    return st.column_text(0);
  }

  [[noreturn]] void no_run(std::string_view operation, const std::string& run_id) const {
    throw StoreError(db.path() + ": " + std::string(operation) + " failed: no run '" + run_id + "'");
  }
};

// ------------------------------------------------------------------------------------ opening

Store Store::open(const std::string& path, bool create, bool read_only) {
  const bool special = path.empty() || path == ":memory:" || path.rfind("file:", 0) == 0;
  if ((read_only || !create) && !special && !std::filesystem::exists(path))
    throw StoreError(path + ": no such results file" +
                     (read_only ? std::string() : std::string(" (create it first)")));
  int flags = read_only ? SQLITE_OPEN_READONLY : SQLITE_OPEN_READWRITE;
  if (create && !read_only) flags |= SQLITE_OPEN_CREATE;
  if (path.rfind("file:", 0) == 0) flags |= SQLITE_OPEN_URI;

  // Reading a WAL-mode file needs PATH-shm, which SQLite cannot create on a read-only file system
  // or in a folder this user may not write: the open failed with "unable to open database file"
  // (tests/faults/faults.py read-only). Without -wal and -shm files the database file is complete
  // (pipeflow closed it cleanly), so it is then read as immutable: no -shm, no locks. (A writer
  // that starts later through a writable view of the folder would go unnoticed by this reader.)
  std::string open_path = path;
  if (read_only && !special) {
    std::error_code e1, e2, e3;
    const auto file = std::filesystem::absolute(path, e1);
    const bool side_files = std::filesystem::exists(path + "-wal", e2) || std::filesystem::exists(path + "-shm", e3);
    if (!e1 && !side_files && ::access(file.parent_path().c_str(), W_OK) != 0) {
      open_path = "file:";
      for (const char c : file.string()) {  // URI: escape what would end or escape the path
        if (c == '%' || c == '?' || c == '#') {
          char hex[4];
          std::snprintf(hex, sizeof hex, "%%%02X", static_cast<unsigned char>(c));
          open_path += hex;
        } else {
          open_path += c;
        }
      }
      open_path += "?mode=ro&immutable=1";
      flags |= SQLITE_OPEN_URI;
    }
  }

  auto impl = std::make_unique<Impl>(Impl{Database(open_path, flags), read_only});
  Database& db = impl->db;
  // SQLite silently opens a file it may not write (permissions, read-only file system) read-only;
  // the first write then failed with "attempt to write a readonly database" (tests/faults/faults.py
  // read-only). Say so before anything starts.
  if (!read_only && !special && sqlite3_db_readonly(db.handle(), "main") == 1)
    throw StoreError(path + ": the results file is read-only (file permissions or a read-only file "
                     "system); run and resume need to write it, status, query and export only read it");

  const std::int64_t app_id = [&] {
    Statement st(db, "PRAGMA application_id");
    return st.step() ? st.column_int64(0) : 0;
  }();
  if (app_id != 0 && app_id != kApplicationId)
    throw StoreError(path + ": not a pipeflow results file (SQLite application_id " +
                     std::to_string(app_id) + ")");
  const int version = user_version(db);
  const int latest = latest_schema_version();
  if (version > latest)
    throw StoreError(path + ": the file has schema version " + std::to_string(version) +
                     ", newer than this build of pipeflow understands (up to " +
                     std::to_string(latest) + "); open it with a newer pipeflow");
  if (version == 0) {
    Statement st(db, "SELECT count(*) FROM sqlite_schema");
    if (st.step() && st.column_int64(0) > 0)
      throw StoreError(path + ": not a pipeflow results file (an SQLite database with other tables)");
  }
  if (read_only) {
    if (version == 0) throw StoreError(path + ": not a pipeflow results file (empty, no schema)");
    if (version < latest)
      throw StoreError(path + ": schema version " + std::to_string(version) + " is older than " +
                       std::to_string(latest) + "; open it once read-write to migrate it");
  } else {
    if (version == 0 && !create)
      throw StoreError(path + ": not a pipeflow results file (empty, no schema)");
    apply_migrations(db, migrations());
  }
  return Store(impl.release());
}

Store::Store(Impl* impl) : impl_(impl) {}
Store::Store(Store&& other) noexcept : impl_(std::exchange(other.impl_, nullptr)) {}
Store& Store::operator=(Store&& other) noexcept {
  if (this != &other) {
    delete impl_;
    impl_ = std::exchange(other.impl_, nullptr);
  }
  return *this;
}
Store::~Store() { delete impl_; }

int Store::schema_version() const { return user_version(impl_->db); }
const std::string& Store::path() const { return impl_->db.path(); }

// ---------------------------------------------------------------------------------- campaigns

void Store::register_campaign(const std::string& name, const std::string& spec_json,
                              const std::vector<std::string>& axes, const std::vector<NewRun>& runs) {
  impl_->require_writable("register_campaign");
  Database& db = impl_->db;
  const std::string where = db.path() + ": register_campaign '" + name + "'";
  // Everything that can be checked without the database, before taking the write lock.
  std::vector<std::string> grids;
  grids.reserve(runs.size());
  for (const auto& run : runs) grids.push_back(grid_object(run.grid_values, where + ", run '" + run.run_id + "'"));

  try {
    Transaction tx(db);
    Statement campaign(db,
                       "INSERT INTO campaigns (name, spec_json, created_at, updated_at) "
                       "VALUES (?1, ?2, " PF_NOW ", " PF_NOW ") "
                       "ON CONFLICT (name) DO UPDATE SET spec_json = excluded.spec_json, "
                       "updated_at = excluded.updated_at WHERE spec_json IS NOT excluded.spec_json");
    campaign.bind_text(1, name).bind_text(2, spec_json).run();

    Statement clear_axes(db, "DELETE FROM campaign_axes WHERE campaign = ?1");
    clear_axes.bind_text(1, name).run();
    Statement axis(db, "INSERT INTO campaign_axes (campaign, position, path) VALUES (?1, ?2, ?3)");
    for (std::size_t i = 0; i < axes.size(); ++i)
      axis.bind_text(1, name).bind_int64(2, static_cast<std::int64_t>(i)).bind_text(3, axes[i]).run();

    Statement run(db,
                  "INSERT INTO runs (run_id, params_json, created_at) VALUES (?1, ?2, " PF_NOW ") "
                  "ON CONFLICT (run_id) DO NOTHING");
    Statement link(db,
                   "INSERT INTO campaign_runs (campaign, run_id, position, grid_json) "
                   "VALUES (?1, ?2, ?3, ?4) ON CONFLICT (campaign, run_id) DO UPDATE SET "
                   "position = excluded.position, grid_json = excluded.grid_json");
    for (std::size_t i = 0; i < runs.size(); ++i) {
      run.bind_text(1, runs[i].run_id).bind_text(2, runs[i].params_json).run();
      link.bind_text(1, name)
          .bind_text(2, runs[i].run_id)
          .bind_int64(3, runs[i].position >= 0 ? runs[i].position : static_cast<std::int64_t>(i))
          .bind_text(4, grids[i])
          .run();
    }
    // Points the edited spec no longer has leave the campaign (their runs and results stay:
    // another campaign may share them, and re-adding the point finds them again).
    db.exec("CREATE TEMP TABLE IF NOT EXISTS pf_keep (run_id TEXT PRIMARY KEY)");
    db.exec("DELETE FROM pf_keep");
    Statement keep(db, "INSERT OR IGNORE INTO pf_keep (run_id) VALUES (?1)");
    for (const auto& r : runs) keep.bind_text(1, r.run_id).run();
    Statement prune(db, "DELETE FROM campaign_runs WHERE campaign = ?1 AND run_id NOT IN (SELECT run_id FROM pf_keep)");
    prune.bind_text(1, name).run();
    tx.commit();
  } catch (const StoreError& e) {
    throw StoreError(std::string(e.what()) + " (in register_campaign '" + name + "')");
  }
}

std::vector<std::string> Store::campaigns() const {
  Statement st(impl_->db, "SELECT name FROM campaigns ORDER BY name");
  std::vector<std::string> names;
  while (st.step()) names.push_back(st.column_text(0));
  return names;
}

std::vector<std::string> Store::campaign_axes(const std::string& campaign) const {
  Statement st(impl_->db, "SELECT path FROM campaign_axes WHERE campaign = ?1 ORDER BY position");
  st.bind_text(1, campaign);
  std::vector<std::string> paths;
  while (st.step()) paths.push_back(st.column_text(0));
  return paths;
}

std::optional<std::string> Store::campaign_spec(const std::string& campaign) const {
  Statement st(impl_->db, "SELECT spec_json FROM campaigns WHERE name = ?1");
  st.bind_text(1, campaign);
  if (!st.step()) return std::nullopt;
  return st.column_text(0);
}

std::vector<RunInfo> Store::runs(const std::string& campaign, const std::string& state) const {
  if (!state.empty() && !is_state(state))
    throw StoreError(path() + ": runs: unknown state '" + state + "'");
  std::string sql = std::string("SELECT ") + kRunColumns + " FROM runs AS r";
  if (!campaign.empty()) sql += " JOIN campaign_runs AS cr ON cr.run_id = r.run_id WHERE cr.campaign = ?1";
  if (!state.empty()) sql += campaign.empty() ? " WHERE r.state = ?2" : " AND r.state = ?2";
  sql += campaign.empty() ? " ORDER BY r.rowid" : " ORDER BY cr.position, r.run_id";
  Statement st(impl_->db, sql);
  if (!campaign.empty()) st.bind_text(1, campaign);
  if (!state.empty()) st.bind_text(2, state);
  std::vector<RunInfo> list;
  while (st.step()) list.push_back(read_run(st));
  return list;
}

std::optional<RunInfo> Store::run(const std::string& run_id) const {
  Statement st(impl_->db, std::string("SELECT ") + kRunColumns + " FROM runs AS r WHERE r.run_id = ?1");
  st.bind_text(1, run_id);
  if (!st.step()) return std::nullopt;
  return read_run(st);
}

std::map<std::string, std::string> Store::grid_values(const std::string& campaign,
                                                      const std::string& run_id) const {
  Statement st(impl_->db, "SELECT grid_json FROM campaign_runs WHERE campaign = ?1 AND run_id = ?2");
  st.bind_text(1, campaign).bind_text(2, run_id);
  std::map<std::string, std::string> values;
  if (!st.step()) return values;
  const json grid = parse_grid(st.column_text(0), path() + ": grid_values of run '" + run_id + "'");
  for (const auto& [key, value] : grid.items()) values[key] = value.dump();
  return values;
}

// ------------------------------------------------------------------------------ run lifecycle

bool Store::claim(const std::string& run_id) {
  impl_->require_writable("claim");
  Statement st(impl_->db,
               "UPDATE runs SET state = 'running', attempts = attempts + 1, started_at = " PF_NOW
               ", finished_at = NULL WHERE run_id = ?1 AND state = 'pending'");
  st.bind_text(1, run_id).run();
  if (impl_->db.changes() == 1) return true;
  if (!impl_->state_of(run_id)) impl_->no_run("claim", run_id);
  return false;
}

void Store::release(const std::string& run_id) {
  impl_->require_writable("release");
  Statement st(impl_->db,
               "UPDATE runs SET state = 'pending', attempts = max(attempts - 1, 0) "
               "WHERE run_id = ?1 AND state = 'running'");
  st.bind_text(1, run_id).run();
}

int Store::requeue_running(const std::string& campaign) {
  impl_->require_writable("requeue_running");
  Statement st(impl_->db,
               "UPDATE runs SET state = 'pending' WHERE state = 'running' AND (?1 = '' OR run_id IN "
               "(SELECT run_id FROM campaign_runs WHERE campaign = ?1))");
  st.bind_text(1, campaign).run();
  return static_cast<int>(impl_->db.changes());
}

int Store::requeue_failed(int max_attempts, const std::string& campaign) {
  impl_->require_writable("requeue_failed");
  Statement st(impl_->db,
               "UPDATE runs SET state = 'pending' WHERE state = 'failed' AND attempts < ?2 AND "
               "(?1 = '' OR run_id IN (SELECT run_id FROM campaign_runs WHERE campaign = ?1))");
  st.bind_text(1, campaign).bind_int64(2, max_attempts).run();
  return static_cast<int>(impl_->db.changes());
}

void Store::set_progress(const std::string& run_id, double progress) {
  impl_->require_writable("set_progress");
  if (!(progress >= 0)) progress = 0;  // also NaN
  if (progress > 1) progress = 1;
  Statement st(impl_->db, "UPDATE runs SET progress = ?2 WHERE run_id = ?1 AND state = 'running'");
  st.bind_text(1, run_id).bind_double(2, progress).run();
  if (impl_->db.changes() == 0 && !impl_->state_of(run_id)) impl_->no_run("set_progress", run_id);
}

void Store::finish(const std::string& run_id, const RunResults& results) {
  impl_->require_writable("finish");
  Database& db = impl_->db;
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
  const auto state = impl_->state_of(run_id);
  if (!state) impl_->no_run("finish", run_id);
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
  impl_->require_writable("put_scalars");
  Database& db = impl_->db;
  Transaction tx(db);
  const auto state = impl_->state_of(run_id);
  if (!state) impl_->no_run("put_scalars", run_id);
  if (*state != kDone)
    throw StoreError(db.path() + ": put_scalars of run '" + run_id + "' failed: the run is " + *state +
                     ", not done");
  Statement st(db, "INSERT OR REPLACE INTO results (run_id, name, value) VALUES (?1, ?2, ?3)");
  for (const auto& [name, value] : scalars) st.bind_text(1, run_id).bind_text(2, name).bind_double(3, value).run();
  tx.commit();
}

void Store::fail(const std::string& run_id, const std::string& error) {
  impl_->require_writable("fail");
  Statement st(impl_->db,
               "UPDATE runs SET state = 'failed', error = ?2, finished_at = " PF_NOW
               " WHERE run_id = ?1 AND state = 'running'");
  st.bind_text(1, run_id).bind_text(2, error).run();
  if (impl_->db.changes() == 1) return;
  const auto state = impl_->state_of(run_id);
  if (!state) impl_->no_run("fail", run_id);
  throw StoreError(path() + ": fail of run '" + run_id + "' failed: the run is " + *state +
                   ", not running");
}

// -------------------------------------------------------------------------------- checkpoints

void Store::save_checkpoint(const std::string& run_id, std::int64_t step,
                            const std::vector<std::uint8_t>& blob) {
  impl_->require_writable("save_checkpoint");
  Database& db = impl_->db;
  const std::uint32_t checksum = crc32(blob.data(), blob.size());
  Transaction tx(db);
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
  tx.commit();
}

std::optional<Checkpoint> Store::latest_checkpoint(const std::string& run_id, std::string* warning) const {
  if (warning) warning->clear();
  Statement st(impl_->db,
               "SELECT step, checksum, data FROM checkpoints WHERE run_id = ?1 ORDER BY id DESC");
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

// ------------------------------------------------------------------------------------ reading

std::vector<StateCounts> Store::counts() const {
  Statement st(impl_->db,
               "SELECT c.name, "
               "coalesce(sum(r.state = 'pending'), 0), coalesce(sum(r.state = 'running'), 0), "
               "coalesce(sum(r.state = 'done'), 0), coalesce(sum(r.state = 'failed'), 0) "
               "FROM campaigns AS c "
               "LEFT JOIN campaign_runs AS cr ON cr.campaign = c.name "
               "LEFT JOIN runs AS r ON r.run_id = cr.run_id "
               "GROUP BY c.name ORDER BY c.name");
  std::vector<StateCounts> list;
  while (st.step())
    list.push_back({st.column_text(0), st.column_int64(1), st.column_int64(2), st.column_int64(3),
                    st.column_int64(4)});
  return list;
}

std::map<std::string, double> Store::scalars(const std::string& run_id) const {
  Statement st(impl_->db, "SELECT name, value FROM results WHERE run_id = ?1");
  st.bind_text(1, run_id);
  std::map<std::string, double> values;
  while (st.step()) values[st.column_text(0)] = real_or_nan(st, 1);
  return values;
}

std::vector<SeriesColumn> Store::series(const std::string& run_id) const {
  Statement st(impl_->db, "SELECT name, length, data FROM series WHERE run_id = ?1 ORDER BY position");
  st.bind_text(1, run_id);
  std::vector<SeriesColumn> columns;
  while (st.step()) {
    SeriesColumn column;
    column.name = st.column_text(0);
    const std::string what = path() + ": series '" + column.name + "' of run '" + run_id + "'";
    column.values = decode_f64le(st.column_blob(2), what);
    if (static_cast<std::int64_t>(column.values.size()) != st.column_int64(1))
      throw StoreError(what + ": length " + std::to_string(st.column_int64(1)) + " but " +
                       std::to_string(column.values.size()) + " values");
    columns.push_back(std::move(column));
  }
  return columns;
}

std::vector<SpaceTimeMap> Store::maps(const std::string& run_id) const {
  Statement st(impl_->db,
               "SELECT name, rows, cols, t0, dt, z0, dz, data FROM maps WHERE run_id = ?1 ORDER BY name");
  st.bind_text(1, run_id);
  std::vector<SpaceTimeMap> list;
  while (st.step()) {
    SpaceTimeMap m;
    m.name = st.column_text(0);
    m.rows = static_cast<int>(st.column_int64(1));
    m.cols = static_cast<int>(st.column_int64(2));
    m.t0 = real_or_nan(st, 3);
    m.dt = real_or_nan(st, 4);
    m.z0 = real_or_nan(st, 5);
    m.dz = real_or_nan(st, 6);
    const std::string what = path() + ": map '" + m.name + "' of run '" + run_id + "'";
    m.data = decode_f32le(st.column_blob(7), what);
    if (m.data.size() != static_cast<std::size_t>(m.rows) * static_cast<std::size_t>(m.cols))
      throw StoreError(what + ": " + std::to_string(m.rows) + " x " + std::to_string(m.cols) +
                       " but " + std::to_string(m.data.size()) + " values");
    list.push_back(std::move(m));
  }
  return list;
}

Table Store::query(const std::string& sql) const {
  Database& db = impl_->db;
  const auto refused = [&](std::string_view why) {
    return StoreError(db.path() + ": query refused: " + std::string(why) +
                      "; only a single read-only statement is allowed (SELECT, WITH ... SELECT, "
                      "EXPLAIN, or a PRAGMA that reads) [SQL: " + sql + "]");
  };
  std::optional<Statement> st;
  sqlite3_set_authorizer(db.handle(), read_only_authorizer, nullptr);
  try {
    st.emplace(db, sql);
  } catch (const StoreError&) {
    const bool denied = (sqlite3_extended_errcode(db.handle()) & 0xFF) == SQLITE_AUTH;
    sqlite3_set_authorizer(db.handle(), nullptr, nullptr);
    if (denied) throw refused("the statement reads and writes more than tables and views");
    throw;
  }
  sqlite3_set_authorizer(db.handle(), nullptr, nullptr);
  if (!st->readonly()) throw refused("the statement would change the database");

  Table table;
  for (int c = 0; c < st->column_count(); ++c) table.columns.push_back(st->column_name(c));
  while (st->step()) {
    std::vector<Value> row;
    row.reserve(table.columns.size());
    for (int c = 0; c < st->column_count(); ++c) row.push_back(column_value(*st, c));
    table.rows.push_back(std::move(row));
  }
  return table;
}

Table Store::campaign_table(const std::string& campaign) const {
  const Database& db = impl_->db;
  if (!campaign_spec(campaign)) throw StoreError(path() + ": campaign_table: no campaign '" + campaign + "'");
  const auto axes = campaign_axes(campaign);

  std::vector<std::string> names;
  {
    Statement st(db,
                 "SELECT DISTINCT res.name FROM results AS res "
                 "JOIN campaign_runs AS cr ON cr.run_id = res.run_id "
                 "WHERE cr.campaign = ?1 ORDER BY res.name");
    st.bind_text(1, campaign);
    while (st.step()) names.push_back(st.column_text(0));
  }

  Table table;
  table.columns.push_back("run_id");
  for (const auto& axis : axes) table.columns.push_back(axis);
  table.columns.push_back("state");
  for (const auto& name : names) table.columns.push_back(name);
  const std::size_t first_result = 2 + axes.size();

  std::unordered_map<std::string, std::size_t> row_of;
  {
    Statement st(db,
                 "SELECT cr.run_id, r.state, cr.grid_json FROM campaign_runs AS cr "
                 "JOIN runs AS r ON r.run_id = cr.run_id "
                 "WHERE cr.campaign = ?1 ORDER BY cr.position, cr.run_id");
    st.bind_text(1, campaign);
    while (st.step()) {
      std::vector<Value> row(table.columns.size(), nullptr);
      const std::string run_id = st.column_text(0);
      row[0] = run_id;
      const json grid = parse_grid(st.column_text(2), path() + ": campaign_table, run '" + run_id + "'");
      for (std::size_t a = 0; a < axes.size(); ++a) {
        const auto it = grid.find(axes[a]);
        if (it != grid.end()) row[1 + a] = grid_cell(*it);
      }
      row[1 + axes.size()] = st.column_text(1);
      row_of[run_id] = table.rows.size();
      table.rows.push_back(std::move(row));
    }
  }

  std::unordered_map<std::string, std::size_t> column_of;
  for (std::size_t i = 0; i < names.size(); ++i) column_of[names[i]] = first_result + i;
  {
    Statement st(db,
                 "SELECT res.run_id, res.name, res.value FROM results AS res "
                 "JOIN campaign_runs AS cr ON cr.run_id = res.run_id WHERE cr.campaign = ?1");
    st.bind_text(1, campaign);
    while (st.step()) {
      const auto row = row_of.find(st.column_text(0));
      const auto column = column_of.find(st.column_text(1));
      if (row == row_of.end() || column == column_of.end()) continue;
      table.rows[row->second][column->second] = column_value(st, 2);
    }
  }
  return table;
}

// ------------------------------------------------------------------------------------ merging

Store::MergeReport Store::merge_from(const std::string& source) {
  impl_->require_writable("merge");
  Database& db = impl_->db;
  const std::string where = db.path() + ": merge of " + source;
  {
    // The source must be a pipeflow results file of the same schema version (read-only check).
    Store src = Store::open(source, false, true);
    if (src.schema_version() != schema_version())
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
    db.exec("INSERT INTO main.runs (run_id, state, params_json, attempts, error, stop_reason, progress, wall_seconds, "
            "engine_version, created_at, started_at, finished_at) "
            "SELECT run_id, CASE WHEN state = 'done' THEN 'done' ELSE 'pending' END, params_json, "
            "CASE WHEN state = 'done' THEN attempts ELSE 0 END, NULL, stop_reason, "
            "CASE WHEN state = 'done' THEN progress ELSE 0 END, wall_seconds, engine_version, created_at, "
            "started_at, finished_at FROM src.runs WHERE true ON CONFLICT (run_id) DO NOTHING");
    report.runs_added = static_cast<std::int64_t>(db.changes());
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

#undef PF_NOW

}  // namespace pipeflow::db
