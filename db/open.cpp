// Opening a results file: Reader::open (read-only, never creates or migrates) and Store::open
// (read-write, creates on request, migrates). Both refuse what is not a pipeflow results file
// of a schema version this build understands, with a message that names the file.
#include <cstdio>
#include <filesystem>
#include <string_view>
#include <system_error>
#include <utility>

#include <unistd.h>  // access

#include "db/reader.hpp"
#include "db/schema.hpp"
#include "db/sqlite.hpp"
#include "db/store.hpp"

namespace pipeflow::db {
namespace {

/// In-memory databases, temporary files and URIs: no file to look for on disk.
bool is_special(const std::string& path) {
  return path.empty() || path == ":memory:" || path.rfind("file:", 0) == 0;
}

/// `file` as an SQLite URI that reads it as immutable (no -shm, no locks).
std::string immutable_uri(const std::filesystem::path& file) {
  std::string uri = "file:";
  for (const char c : file.string()) {  // escape what would end or escape the path
    if (c == '%' || c == '?' || c == '#') {
      char hex[4];
      std::snprintf(hex, sizeof hex, "%%%02X", static_cast<unsigned char>(c));
      uri += hex;
    } else {
      uri += c;
    }
  }
  return uri + "?mode=ro&immutable=1";
}

/// The file's schema version, after refusing a file of another application, a version newer
/// than this build knows, and an SQLite file with tables but no pipeflow schema.
int checked_version(const Database& db, const std::string& path) {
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
  return version;
}

}  // namespace

// -------------------------------------------------------------------------------- Reader

Reader Reader::open(const std::string& path, bool snapshot) {
  const bool special = is_special(path);
  if (!special && !std::filesystem::exists(path)) throw StoreError(path + ": no such results file");
  int flags = SQLITE_OPEN_READONLY;
  if (path.rfind("file:", 0) == 0) flags |= SQLITE_OPEN_URI;

  // Reading a WAL-mode file needs PATH-shm, which SQLite cannot create on a read-only file system
  // or in a folder this user may not write: the open failed with "unable to open database file"
  // (tests/faults/faults.py read-only). Without -wal and -shm files the database file is complete
  // (pipeflow closed it cleanly), so it is then read as immutable: no -shm, no locks. (A writer
  // that starts later through a writable view of the folder would go unnoticed by this reader.)
  // A snapshot (the caller's promise that nothing writes the file meanwhile) is read so too, in
  // any folder.
  std::string open_path = path;
  if (!special) {
    std::error_code e1, e2, e3, e4;
    const auto file = std::filesystem::absolute(path, e1);
    const bool wal = std::filesystem::exists(path + "-wal", e2);
    const bool side_files = wal || std::filesystem::exists(path + "-shm", e3);
    // A snapshot with an empty -wal (left by earlier readers: a read-only connection cannot
    // delete it) is complete in the database file too.
    const bool wal_empty = !wal || (std::filesystem::file_size(path + "-wal", e4) == 0 && !e4);
    const bool complete = snapshot ? wal_empty : !side_files;
    if (!e1 && complete && (snapshot || ::access(file.parent_path().c_str(), W_OK) != 0)) {
      open_path = immutable_uri(file);
      flags |= SQLITE_OPEN_URI;
    }
  }

  auto db = std::make_unique<Database>(open_path, flags);
  const int version = checked_version(*db, path);
  if (version == 0) throw StoreError(path + ": not a pipeflow results file (empty, no schema)");
  // A file a few versions behind is read as it is when what it lacks is only views: this
  // connection gets them as TEMP views (nothing in the file changes). Otherwise it is refused.
  for (const auto& m : migrations()) {
    if (m.version <= version) continue;
    if (m.reader_sql.empty())
      throw StoreError(path + ": schema version " + std::to_string(version) + " is older than " +
                       std::to_string(latest_schema_version()) + "; open it once read-write to migrate it");
  }
  for (const auto& m : migrations())
    if (m.version > version) db->exec(m.reader_sql);
  return Reader(std::move(db));
}

Reader::Reader(std::unique_ptr<Database> db) : db_(std::move(db)) {}
Reader::Reader(Reader&&) noexcept = default;
Reader& Reader::operator=(Reader&&) noexcept = default;
Reader::~Reader() = default;

int Reader::schema_version() const { return user_version(db()); }
const std::string& Reader::path() const { return db().path(); }

// --------------------------------------------------------------------------------- Store

Store Store::open(const std::string& path, OpenOptions options) {
  const bool special = is_special(path);
  if (!options.create && !special && !std::filesystem::exists(path))
    throw StoreError(path + ": no such results file (create it first)");
  int flags = SQLITE_OPEN_READWRITE;
  if (options.create) flags |= SQLITE_OPEN_CREATE;
  if (path.rfind("file:", 0) == 0) flags |= SQLITE_OPEN_URI;

  auto db = std::make_unique<Database>(path, flags);
  // SQLite silently opens a file it may not write (permissions, read-only file system) read-only;
  // the first write then failed with "attempt to write a readonly database" (tests/faults/faults.py
  // read-only). Say so before anything starts.
  if (!special && sqlite3_db_readonly(db->handle(), "main") == 1)
    throw StoreError(path + ": the results file is read-only (file permissions or a read-only file "
                     "system); run and resume need to write it, status, query and export only read it");
  const int version = checked_version(*db, path);
  if (version == 0 && !options.create)
    throw StoreError(path + ": not a pipeflow results file (empty, no schema)");
  apply_migrations(*db, migrations());
  return Store(std::move(db));
}

Store::Store(std::unique_ptr<Database> db) : Reader(std::move(db)) {}

}  // namespace pipeflow::db
