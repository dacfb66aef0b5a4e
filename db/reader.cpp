// The read side: runs, their state counts and results, arbitrary read-only queries (with the
// authorizer that keeps them read-only) and the wide per-campaign table.
#include <algorithm>
#include <cctype>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>
#include <string_view>
#include <unordered_map>
#include <utility>

#include "db/codec.hpp"
#include "db/reader.hpp"
#include "db/sqlite.hpp"

namespace pipeflow::db {
namespace {

using nlohmann::json;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

bool is_state(std::string_view s) { return s == kPending || s == kRunning || s == kDone || s == kFailed; }

/// A REAL column, NULL read back as NaN.
double real_or_nan(const Statement& st, int column) {
  return st.column_is_null(column) ? kNaN : st.column_double(column);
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
// through (BEGIN/COMMIT/SAVEPOINT, ATTACH/DETACH, PRAGMAs that change connection settings,
// load_extension). `denied` (a bool) records a refusal: prepare does not always report it as
// SQLITE_AUTH (CREATE TEMP TABLE comes back as SQLITE_SCHEMA, "not authorized").
bool is_schema_table(const char* name) {
  for (const char* t : {"sqlite_master", "sqlite_schema", "sqlite_temp_master", "sqlite_temp_schema"})
    if (sqlite3_stricmp(name, t) == 0) return true;
  return false;
}

int decide(int action, const char* arg1, const char* arg2) {
  switch (action) {
    case SQLITE_FUNCTION:  // arg2: the function's name
      return arg2 && sqlite3_stricmp(arg2, "load_extension") == 0 ? SQLITE_DENY : SQLITE_OK;
    case SQLITE_SELECT:
    case SQLITE_READ:
    case SQLITE_RECURSIVE:
      return SQLITE_OK;
    case SQLITE_UPDATE:  // arg1: the table
      // A table-valued function (json_each, json_tree, pragma_table_info, dbstat) declares its
      // columns when the statement is prepared, and SQLite asks the authorizer to update every
      // column of sqlite_master while it parses that declaration; nothing is written. A real
      // UPDATE of sqlite_master is refused by SQLite itself ("may not be modified": writable_schema
      // is one of the refused pragmas), and every statement must still pass sqlite3_stmt_readonly.
      return arg1 && is_schema_table(arg1) ? SQLITE_OK : SQLITE_DENY;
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

int read_only_authorizer(void* denied, int action, const char* arg1, const char* arg2, const char*,
                         const char*) {
  const int verdict = decide(action, arg1, arg2);
  if (verdict == SQLITE_DENY) *static_cast<bool*>(denied) = true;
  return verdict;
}

/// Installs the read-only authorizer on a connection for as long as it lives.
class ReadOnlyAuthorizer {
 public:
  explicit ReadOnlyAuthorizer(const Database& db) : db_(db.handle()) {
    sqlite3_set_authorizer(db_, read_only_authorizer, &denied_);
  }
  ~ReadOnlyAuthorizer() { sqlite3_set_authorizer(db_, nullptr, nullptr); }
  ReadOnlyAuthorizer(const ReadOnlyAuthorizer&) = delete;
  ReadOnlyAuthorizer& operator=(const ReadOnlyAuthorizer&) = delete;
  /// Something was refused since the authorizer was installed.
  bool denied() const { return denied_; }

 private:
  sqlite3* db_;
  bool denied_ = false;
};

}  // namespace

// ------------------------------------------------------------------------------------ runs

std::vector<RunInfo> Reader::runs(const std::string& campaign, const std::string& state) const {
  if (!state.empty() && !is_state(state))
    throw StoreError(path() + ": runs: unknown state '" + state + "'");
  std::string sql = std::string("SELECT ") + kRunColumns + " FROM runs AS r";
  if (!campaign.empty()) sql += " JOIN campaign_runs AS cr ON cr.run_id = r.run_id WHERE cr.campaign = ?1";
  if (!state.empty()) sql += campaign.empty() ? " WHERE r.state = ?2" : " AND r.state = ?2";
  sql += campaign.empty() ? " ORDER BY r.rowid" : " ORDER BY cr.position, r.run_id";
  Statement st(db(), sql);
  if (!campaign.empty()) st.bind_text(1, campaign);
  if (!state.empty()) st.bind_text(2, state);
  std::vector<RunInfo> list;
  while (st.step()) list.push_back(read_run(st));
  return list;
}

std::optional<RunInfo> Reader::run(const std::string& run_id) const {
  Statement st(db(), std::string("SELECT ") + kRunColumns + " FROM runs AS r WHERE r.run_id = ?1");
  st.bind_text(1, run_id);
  if (!st.step()) return std::nullopt;
  return read_run(st);
}

std::vector<StateCounts> Reader::counts() const {
  Statement st(db(),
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

// ------------------------------------------------------------------------------- results

std::map<std::string, double> Reader::scalars(const std::string& run_id) const {
  Statement st(db(), "SELECT name, value FROM results WHERE run_id = ?1");
  st.bind_text(1, run_id);
  std::map<std::string, double> values;
  while (st.step()) values[st.column_text(0)] = real_or_nan(st, 1);
  return values;
}

std::vector<SeriesColumn> Reader::series(const std::string& run_id) const {
  Statement st(db(), "SELECT name, length, data FROM series WHERE run_id = ?1 ORDER BY position");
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

std::vector<SpaceTimeMap> Reader::maps(const std::string& run_id) const {
  Statement st(db(), "SELECT name, rows, cols, t0, dt, z0, dz, data FROM maps WHERE run_id = ?1 ORDER BY name");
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

// --------------------------------------------------------------------------------- tables

Table Reader::point_results() const { return query("SELECT * FROM point_results"); }

Table Reader::query(const std::string& sql) const {
  const Database& db = this->db();
  const auto refused = [&](std::string_view why) {
    return QueryRefused(db.path() + ": query refused: " + std::string(why) +
                        "; only a single read-only statement is allowed (SELECT, WITH ... SELECT, "
                        "EXPLAIN, or a PRAGMA that reads) [SQL: " + sql + "]");
  };
  std::optional<Statement> st;
  {
    const ReadOnlyAuthorizer reading_only(db);
    try {
      st.emplace(db, sql);
    } catch (const NotOneStatement&) {
      throw refused("the text is not exactly one statement");
    } catch (const StoreError& e) {
      // The authorizer's refusal (usually SQLITE_AUTH from prepare); any other failure (syntax,
      // no such table, I/O) is not a refusal and keeps its own message.
      // "may not be modified": an UPDATE of sqlite_master, which the authorizer lets through for
      // the table-valued functions and SQLite itself refuses.
      const std::string_view message = e.what();
      if (reading_only.denied() || (sqlite3_extended_errcode(db.handle()) & 0xFF) == SQLITE_AUTH ||
          message.find("may not be modified") != std::string_view::npos)
        throw refused("the statement reads and writes more than tables and views");
      throw;
    }
  }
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

Table Reader::campaign_table(const std::string& campaign) const {
  if (!campaign_spec(campaign)) throw StoreError(path() + ": campaign_table: no campaign '" + campaign + "'");
  const auto axes = campaign_axes(campaign);

  std::vector<std::string> names;
  {
    Statement st(db(),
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
    Statement st(db(),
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
    Statement st(db(),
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

}  // namespace pipeflow::db
