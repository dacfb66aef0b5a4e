#include "db/sqlite.hpp"

#include <limits>
#include <utility>

namespace pipeflow::db {

std::string error_text(std::string_view path, std::string_view what, std::string_view detail,
                       std::string_view sql) {
  std::string text;
  text.append(path.empty() ? std::string_view("(no file)") : path);
  text.append(": ").append(what).append(" failed: ").append(detail);
  if (!sql.empty()) text.append(" [SQL: ").append(sql).append("]");
  return text;
}

// ---------------------------------------------------------------------------------- Database

Database::Database(std::string path, int flags)
    : path_(std::move(path)), read_only_((flags & SQLITE_OPEN_READONLY) != 0) {
  const int rc = sqlite3_open_v2(path_.c_str(), &db_, flags, nullptr);
  if (rc != SQLITE_OK) {
    // sqlite3_open_v2 usually returns a handle even on failure; it carries the message.
    std::string detail = db_ ? sqlite3_errmsg(db_) : sqlite3_errstr(rc);
    close();
    throw StoreError(error_text(path_, read_only_ ? "open (read-only)" : "open", detail));
  }
  sqlite3_extended_result_codes(db_, 1);
  try {
    if (sqlite3_busy_timeout(db_, kBusyTimeoutMs) != SQLITE_OK) raise("busy_timeout");
    exec("PRAGMA foreign_keys = ON");
    // A file SQLite could only open for reading (permissions, a read-only file system) cannot be
    // switched to WAL; on a read-only mount the attempt failed with "unable to open database
    // file" (no -shm can be created there), hiding the reason. Leave such a connection as it is:
    // Store::open then says the file is read-only (tests/faults/faults.py read-only-mount).
    if (!read_only_ && sqlite3_db_readonly(db_, "main") != 1) {
      const std::string mode = [&] {
        Statement wal(*this, "PRAGMA journal_mode = WAL");
        return wal.step() ? wal.column_text(0) : std::string();
      }();
      if (mode != "wal" && mode != "memory")
        throw StoreError(error_text(path_, "PRAGMA journal_mode = WAL",
                                    "journal mode is '" + mode + "' (WAL not supported here?)"));
    }
  } catch (...) {
    close();
    throw;
  }
}

Database::~Database() { close(); }

Database::Database(Database&& other) noexcept
    : db_(std::exchange(other.db_, nullptr)),
      path_(std::move(other.path_)),
      read_only_(other.read_only_) {}

Database& Database::operator=(Database&& other) noexcept {
  if (this != &other) {
    close();
    db_ = std::exchange(other.db_, nullptr);
    path_ = std::move(other.path_);
    read_only_ = other.read_only_;
  }
  return *this;
}

void Database::close() noexcept {
  // sqlite3_close_v2 defers the close until the last statement is finalized, so a stray
  // Statement cannot make this fail.
  if (db_) sqlite3_close_v2(db_);
  db_ = nullptr;
}

void Database::exec(const std::string& sql) {
  char* message = nullptr;
  const int rc = sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &message);
  if (rc != SQLITE_OK) {
    std::string detail = message ? message : sqlite3_errstr(rc);
    sqlite3_free(message);
    throw StoreError(error_text(path_, "exec", detail, sql));
  }
}

std::int64_t Database::changes() const { return sqlite3_changes64(db_); }

bool Database::in_transaction() const { return sqlite3_get_autocommit(db_) == 0; }

std::string Database::journal_mode() const {
  Statement mode(*this, "PRAGMA journal_mode");
  return mode.step() ? mode.column_text(0) : std::string();
}

void Database::raise(std::string_view what, std::string_view sql) const {
  throw StoreError(error_text(path_, what, db_ ? sqlite3_errmsg(db_) : "no connection", sql));
}

// --------------------------------------------------------------------------------- Statement

Statement::Statement(const Database& db, std::string_view sql) : db_(db.handle()), path_(db.path()) {
  if (sql.size() > static_cast<std::size_t>(std::numeric_limits<int>::max()))
    throw StoreError(error_text(path_, "prepare", "SQL text too long"));
  const char* tail = nullptr;
  const int rc = sqlite3_prepare_v2(db_, sql.data(), static_cast<int>(sql.size()), &stmt_, &tail);
  if (rc != SQLITE_OK) {
    std::string detail = sqlite3_errmsg(db_);
    finalize();
    throw StoreError(error_text(path_, "prepare", detail, sql));
  }
  if (!stmt_) throw NotOneStatement(error_text(path_, "prepare", "no SQL statement in the text", sql));
  // Whatever follows the first statement must be blank or comments: preparing it yields nothing.
  const auto rest = static_cast<std::size_t>(sql.data() + sql.size() - tail);
  if (tail && rest > 0) {
    sqlite3_stmt* next = nullptr;
    const int next_rc = sqlite3_prepare_v2(db_, tail, static_cast<int>(rest), &next, nullptr);
    const bool more = next_rc != SQLITE_OK || next != nullptr;
    sqlite3_finalize(next);
    if (more) {
      finalize();
      throw NotOneStatement(error_text(path_, "prepare", "more than one SQL statement in the text", sql));
    }
  }
}

Statement::~Statement() { finalize(); }

Statement::Statement(Statement&& other) noexcept
    : stmt_(std::exchange(other.stmt_, nullptr)),
      db_(std::exchange(other.db_, nullptr)),
      path_(std::move(other.path_)) {}

Statement& Statement::operator=(Statement&& other) noexcept {
  if (this != &other) {
    finalize();
    stmt_ = std::exchange(other.stmt_, nullptr);
    db_ = std::exchange(other.db_, nullptr);
    path_ = std::move(other.path_);
  }
  return *this;
}

void Statement::finalize() noexcept {
  if (stmt_) sqlite3_finalize(stmt_);
  stmt_ = nullptr;
}

void Statement::raise(std::string_view what) const {
  throw StoreError(error_text(path_, what, sqlite3_errmsg(db_), stmt_ ? sqlite3_sql(stmt_) : ""));
}

void Statement::check_bind(int rc, int index) {
  if (rc != SQLITE_OK) raise("bind of parameter " + std::to_string(index));
}

Statement& Statement::bind_int64(int index, std::int64_t value) {
  check_bind(sqlite3_bind_int64(stmt_, index, value), index);
  return *this;
}

Statement& Statement::bind_double(int index, double value) {
  check_bind(sqlite3_bind_double(stmt_, index, value), index);
  return *this;
}

Statement& Statement::bind_text(int index, std::string_view value) {
  check_bind(sqlite3_bind_text64(stmt_, index, value.data(), value.size(), SQLITE_TRANSIENT,
                                 SQLITE_UTF8),
             index);
  return *this;
}

Statement& Statement::bind_blob(int index, const void* data, std::size_t bytes) {
  // sqlite3_bind_blob with a null pointer would bind NULL; an empty blob must stay a blob.
  const int rc = (bytes == 0 || data == nullptr)
                     ? sqlite3_bind_zeroblob(stmt_, index, 0)
                     : sqlite3_bind_blob64(stmt_, index, data, bytes, SQLITE_TRANSIENT);
  check_bind(rc, index);
  return *this;
}

Statement& Statement::bind_null(int index) {
  check_bind(sqlite3_bind_null(stmt_, index), index);
  return *this;
}

bool Statement::step() {
  const int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  raise("step");
}

void Statement::run() {
  if (step()) {
    reset();
    throw StoreError(error_text(path_, "run", "the statement returned rows", sql()));
  }
  reset();
}

void Statement::reset() noexcept {
  sqlite3_reset(stmt_);
  sqlite3_clear_bindings(stmt_);
}

int Statement::column_count() const { return sqlite3_column_count(stmt_); }

std::string Statement::column_name(int column) const {
  const char* name = sqlite3_column_name(stmt_, column);
  return name ? name : "";
}

int Statement::column_type(int column) const { return sqlite3_column_type(stmt_, column); }

std::int64_t Statement::column_int64(int column) const { return sqlite3_column_int64(stmt_, column); }

double Statement::column_double(int column) const { return sqlite3_column_double(stmt_, column); }

std::string Statement::column_text(int column) const {
  const auto* text = sqlite3_column_text(stmt_, column);
  if (!text) return {};
  const int bytes = sqlite3_column_bytes(stmt_, column);
  return std::string(reinterpret_cast<const char*>(text), static_cast<std::size_t>(bytes));
}

std::vector<std::uint8_t> Statement::column_blob(int column) const {
  const auto* data = static_cast<const std::uint8_t*>(sqlite3_column_blob(stmt_, column));
  const int bytes = sqlite3_column_bytes(stmt_, column);
  if (!data || bytes <= 0) return {};
  return std::vector<std::uint8_t>(data, data + bytes);
}

bool Statement::readonly() const { return sqlite3_stmt_readonly(stmt_) != 0; }

std::string Statement::sql() const {
  const char* text = stmt_ ? sqlite3_sql(stmt_) : nullptr;
  return text ? text : "";
}

// ------------------------------------------------------------------------------- Transaction

Transaction::Transaction(Database& db) : db_(db) { db_.exec("BEGIN IMMEDIATE"); }

Transaction::~Transaction() {
  // If SQLite already rolled back on its own (e.g. disk full), there is nothing left to undo.
  if (!committed_ && db_.in_transaction()) sqlite3_exec(db_.handle(), "ROLLBACK", nullptr, nullptr, nullptr);
}

void Transaction::commit() {
  db_.exec("COMMIT");
  committed_ = true;
}

}  // namespace pipeflow::db
