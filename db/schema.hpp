// The versioned schema of the results file. The version lives in PRAGMA user_version (0 = empty
// file); each migration takes the file from version - 1 to version in one transaction, so a
// failed migration leaves the file exactly as it was. Append new migrations; never edit one that
// has shipped. See docs/schema.md.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "db/sqlite.hpp"

namespace pipeflow::db {

struct Migration {
  int version;               ///< the version the file has after this migration
  std::string description;
  std::string sql;           ///< one or more statements
  /// For a migration that only adds views: the same views as TEMP views, which a read-only
  /// Reader creates on its own connection for a file not yet migrated (it changes nothing in the
  /// file). Empty: a Reader refuses a file older than this migration.
  std::string reader_sql = {};
};

/// PRAGMA application_id of a pipeflow results file: "PFLW".
inline constexpr std::int64_t kApplicationId = 0x50464C57;

/// The migrations of this build, in order (v1 = the initial schema).
const std::vector<Migration>& migrations();
/// The newest schema version this build knows.
int latest_schema_version();
/// True when versions a and b have the same tables: every migration between them only adds
/// views (Migration::reader_sql), so rows copy from one to the other as they are.
bool same_tables(int a, int b);

int user_version(const Database& db);

/// Applies, in order, every migration newer than the file's version, each in its own
/// transaction (BEGIN IMMEDIATE; the version is re-read inside it, so two processes opening a
/// fresh file together do not both migrate). Returns how many were applied. Throws StoreError
/// if the file is newer than the newest migration or a migration fails (that one rolled back).
int apply_migrations(Database& db, const std::vector<Migration>& list);

}  // namespace pipeflow::db
