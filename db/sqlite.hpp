// Thin RAII over the SQLite C API: a connection, a prepared statement, a transaction. Nothing
// here knows about campaigns or runs; every failure throws StoreError naming the file, the
// operation and (where there is one) the SQL, with sqlite3_errmsg.
//
// Threading: a Database and its Statements belong to one thread at a time (one connection per
// thread, or a single writer that the workers hand their results to).
#pragma once
#include <sqlite3.h>

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "db/error.hpp"

namespace pipeflow::db {

/// Builds the StoreError text: "<path>: <what> failed: <sqlite message> [SQL: <sql>]".
std::string error_text(std::string_view path, std::string_view what, std::string_view detail,
                       std::string_view sql = {});

/// One connection. Opening sets busy_timeout (10 s) and foreign_keys = ON, and, for a writable
/// connection, journal_mode = WAL (readers never block the writer nor the writer the readers).
class Database {
 public:
  static constexpr int kReadWriteCreate = SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE;
  static constexpr int kBusyTimeoutMs = 10'000;

  /// `flags` are SQLITE_OPEN_* flags (READONLY, READWRITE, CREATE, URI, MEMORY, ...).
  explicit Database(std::string path, int flags = kReadWriteCreate);
  ~Database();
  Database(Database&& other) noexcept;
  Database& operator=(Database&& other) noexcept;
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;

  /// Runs one or more statements that return no rows of interest (DDL, PRAGMA x = y, ...).
  void exec(const std::string& sql);

  const std::string& path() const { return path_; }
  bool read_only() const { return read_only_; }
  sqlite3* handle() const { return db_; }
  /// Rows changed by the last INSERT / UPDATE / DELETE on this connection.
  std::int64_t changes() const;
  /// True while a transaction is open on this connection.
  bool in_transaction() const;
  /// journal_mode as SQLite reports it ("wal", "delete", "memory", ...).
  std::string journal_mode() const;

  /// Throws StoreError for the connection's current error (sqlite3_errmsg).
  [[noreturn]] void raise(std::string_view what, std::string_view sql = {}) const;

 private:
  void close() noexcept;
  sqlite3* db_ = nullptr;
  std::string path_;
  bool read_only_ = false;
};

/// One prepared statement. Bind indices are 1-based, column indices 0-based (as in SQLite).
/// Reuse: bind, step until false, reset(), bind again. Must not outlive its Database.
/// A text with no statement or more than one (blanks and comments aside) throws NotOneStatement.
class Statement {
 public:
  Statement(const Database& db, std::string_view sql);
  ~Statement();
  Statement(Statement&& other) noexcept;
  Statement& operator=(Statement&& other) noexcept;
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  Statement& bind_int64(int index, std::int64_t value);
  /// NaN is stored as NULL (SQLite has no NaN); ±inf are stored as such.
  Statement& bind_double(int index, double value);
  Statement& bind_text(int index, std::string_view value);
  /// An empty blob is stored as a zero-length blob, not as NULL.
  Statement& bind_blob(int index, const void* data, std::size_t bytes);
  Statement& bind_null(int index);

  /// Advances: true if a row is available, false when the statement has finished.
  bool step();
  /// step() once and expect no row (INSERT / UPDATE / DELETE), then reset() for reuse.
  void run();
  /// Back to the start with all bindings cleared (never throws: a failed step already did).
  void reset() noexcept;

  int column_count() const;
  std::string column_name(int column) const;
  /// SQLITE_INTEGER, SQLITE_FLOAT, SQLITE_TEXT, SQLITE_BLOB or SQLITE_NULL.
  int column_type(int column) const;
  bool column_is_null(int column) const { return column_type(column) == SQLITE_NULL; }
  std::int64_t column_int64(int column) const;
  double column_double(int column) const;
  /// "" for NULL.
  std::string column_text(int column) const;
  /// Empty for NULL.
  std::vector<std::uint8_t> column_blob(int column) const;

  /// sqlite3_stmt_readonly: the statement makes no direct change to the database file.
  bool readonly() const;
  std::string sql() const;
  sqlite3_stmt* handle() const { return stmt_; }

 private:
  [[noreturn]] void raise(std::string_view what) const;
  void check_bind(int rc, int index);
  void finalize() noexcept;
  sqlite3_stmt* stmt_ = nullptr;
  sqlite3* db_ = nullptr;
  std::string path_;
};

/// BEGIN IMMEDIATE in the constructor (takes the write lock now, waiting up to the busy timeout,
/// so the transaction can never fail half-way for lack of the lock); commit() ends it; the
/// destructor rolls back a transaction that was not committed. Not nestable.
class Transaction {
 public:
  explicit Transaction(Database& db);
  ~Transaction();
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;

  void commit();
  bool committed() const { return committed_; }

 private:
  Database& db_;
  bool committed_ = false;
};

}  // namespace pipeflow::db
