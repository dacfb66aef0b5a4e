// The RAII layer over the SQLite C API (db/sqlite.hpp) and the byte helpers (db/codec.hpp).
#include "db/sqlite.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>

#include "db/codec.hpp"
#include "temp_db.hpp"

namespace pipeflow::db {
namespace {

using testing::TempDb;

std::int64_t count(const Database& db, const std::string& table) {
  Statement st(db, "SELECT count(*) FROM " + table);
  EXPECT_TRUE(st.step());
  return st.column_int64(0);
}

TEST(Database, OpensWithWalForeignKeysAndBusyTimeout) {
  TempDb file;
  Database db(file.path());
  EXPECT_EQ(db.journal_mode(), "wal");
  Statement fk(db, "PRAGMA foreign_keys");
  ASSERT_TRUE(fk.step());
  EXPECT_EQ(fk.column_int64(0), 1);
  Statement timeout(db, "PRAGMA busy_timeout");
  ASSERT_TRUE(timeout.step());
  EXPECT_EQ(timeout.column_int64(0), Database::kBusyTimeoutMs);
  EXPECT_FALSE(db.read_only());
  EXPECT_EQ(db.path(), file.path());
}

TEST(Database, OpenFailureNamesTheFile) {
  TempDb file;
  try {
    Database db(file.path(), SQLITE_OPEN_READWRITE);  // no CREATE: the file does not exist
    FAIL() << "opened a missing file";
  } catch (const StoreError& e) {
    EXPECT_NE(std::string(e.what()).find(file.path()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("open"), std::string::npos) << e.what();
  }
}

TEST(Database, ExecErrorNamesFileAndSql) {
  Database db(":memory:");
  try {
    db.exec("CREATE TABLE t (x); CREATE TABLE t (x)");
    FAIL();
  } catch (const StoreError& e) {
    const std::string text = e.what();
    EXPECT_NE(text.find(":memory:"), std::string::npos) << text;
    EXPECT_NE(text.find("already exists"), std::string::npos) << text;
    EXPECT_NE(text.find("CREATE TABLE t"), std::string::npos) << text;
  }
}

TEST(Database, ReadOnlyConnectionCannotWrite) {
  TempDb file;
  {
    Database db(file.path());
    db.exec("CREATE TABLE t (x)");
  }
  Database reader(file.path(), SQLITE_OPEN_READONLY);
  EXPECT_TRUE(reader.read_only());
  EXPECT_EQ(count(reader, "t"), 0);
  EXPECT_THROW(reader.exec("INSERT INTO t VALUES (1)"), StoreError);
}

TEST(Database, IsMovable) {
  Database a(":memory:");
  a.exec("CREATE TABLE t (x)");
  Database b(std::move(a));
  b.exec("INSERT INTO t VALUES (1)");
  EXPECT_EQ(count(b, "t"), 1);
  Database c(":memory:");
  c = std::move(b);
  EXPECT_EQ(count(c, "t"), 1);
}

TEST(Statement, IsReusableWithReset) {
  Database db(":memory:");
  db.exec("CREATE TABLE t (i INTEGER, r REAL, s TEXT, b BLOB, n)");
  Statement insert(db, "INSERT INTO t VALUES (?1, ?2, ?3, ?4, ?5)");
  for (int i = 0; i < 5; ++i) {
    const std::uint8_t bytes[] = {static_cast<std::uint8_t>(i), 0xFF};
    insert.bind_int64(1, i)
        .bind_double(2, i * 0.5)
        .bind_text(3, "row " + std::to_string(i))
        .bind_blob(4, bytes, sizeof bytes)
        .bind_null(5)
        .run();
  }
  EXPECT_EQ(count(db, "t"), 5);

  Statement select(db, "SELECT i, r, s, b, n FROM t WHERE i >= ?1 ORDER BY i");
  for (int round = 0; round < 2; ++round) {  // the same statement, twice
    select.bind_int64(1, 3);
    ASSERT_TRUE(select.step());
    EXPECT_EQ(select.column_count(), 5);
    EXPECT_EQ(select.column_name(2), "s");
    EXPECT_EQ(select.column_type(0), SQLITE_INTEGER);
    EXPECT_EQ(select.column_int64(0), 3);
    EXPECT_EQ(select.column_type(1), SQLITE_FLOAT);
    EXPECT_DOUBLE_EQ(select.column_double(1), 1.5);
    EXPECT_EQ(select.column_text(2), "row 3");
    EXPECT_EQ(select.column_blob(3), (std::vector<std::uint8_t>{3, 0xFF}));
    EXPECT_TRUE(select.column_is_null(4));
    ASSERT_TRUE(select.step());
    EXPECT_EQ(select.column_int64(0), 4);
    EXPECT_FALSE(select.step());
    select.reset();
  }
}

TEST(Statement, EmptyBlobIsNotNullAndNanIsNull) {
  Database db(":memory:");
  db.exec("CREATE TABLE t (b BLOB NOT NULL, r REAL)");
  Statement insert(db, "INSERT INTO t VALUES (?1, ?2)");
  insert.bind_blob(1, nullptr, 0).bind_double(2, std::numeric_limits<double>::quiet_NaN()).run();
  insert.bind_blob(1, nullptr, 0).bind_double(2, std::numeric_limits<double>::infinity()).run();
  Statement select(db, "SELECT typeof(b), length(b), r FROM t ORDER BY rowid");
  ASSERT_TRUE(select.step());
  EXPECT_EQ(select.column_text(0), "blob");
  EXPECT_EQ(select.column_int64(1), 0);
  EXPECT_TRUE(select.column_is_null(2));
  ASSERT_TRUE(select.step());
  EXPECT_TRUE(std::isinf(select.column_double(2)));
}

TEST(Statement, ErrorsNameTheSql) {
  Database db(":memory:");
  db.exec("CREATE TABLE t (x INTEGER PRIMARY KEY)");
  try {
    Statement st(db, "SELEKT * FROM t");
    FAIL();
  } catch (const StoreError& e) {
    EXPECT_NE(std::string(e.what()).find("SELEKT * FROM t"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("prepare"), std::string::npos) << e.what();
  }
  Statement insert(db, "INSERT INTO t VALUES (?1)");
  insert.bind_int64(1, 7).run();
  try {
    insert.bind_int64(1, 7).run();
    FAIL();
  } catch (const StoreError& e) {
    EXPECT_NE(std::string(e.what()).find("UNIQUE constraint failed"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("INSERT INTO t"), std::string::npos) << e.what();
  }
  insert.reset();  // usable again after a failed step
  insert.bind_int64(1, 8).run();
  EXPECT_EQ(count(db, "t"), 2);
  EXPECT_THROW(insert.bind_int64(2, 1), StoreError);  // no parameter 2
}

TEST(Statement, OneStatementOnly) {
  Database db(":memory:");
  db.exec("CREATE TABLE t (x)");
  EXPECT_THROW(Statement(db, "SELECT 1; DELETE FROM t"), StoreError);
  EXPECT_THROW(Statement(db, "   -- only a comment"), StoreError);
  Statement ok(db, "SELECT 1; -- trailing comment\n");
  ASSERT_TRUE(ok.step());
  EXPECT_EQ(ok.column_int64(0), 1);
}

TEST(Statement, IsMovable) {
  Database db(":memory:");
  Statement a(db, "SELECT 42");
  Statement b(std::move(a));
  ASSERT_TRUE(b.step());
  EXPECT_EQ(b.column_int64(0), 42);
  Statement c(db, "SELECT 1");
  c = std::move(b);
  c.reset();
  ASSERT_TRUE(c.step());
  EXPECT_EQ(c.column_int64(0), 42);
  EXPECT_TRUE(c.readonly());
  EXPECT_EQ(c.sql(), "SELECT 42");
}

TEST(Statement, ReadonlyFlag) {
  Database db(":memory:");
  db.exec("CREATE TABLE t (x)");
  EXPECT_TRUE(Statement(db, "SELECT * FROM t").readonly());
  EXPECT_FALSE(Statement(db, "INSERT INTO t VALUES (1)").readonly());
  EXPECT_FALSE(Statement(db, "DELETE FROM t").readonly());
}

TEST(Transaction, CommitKeepsAndExceptionRollsBack) {
  Database db(":memory:");
  db.exec("CREATE TABLE t (x)");
  {
    Transaction tx(db);
    db.exec("INSERT INTO t VALUES (1)");
    tx.commit();
    EXPECT_TRUE(tx.committed());
  }
  EXPECT_EQ(count(db, "t"), 1);
  EXPECT_FALSE(db.in_transaction());

  EXPECT_THROW(
      {
        Transaction tx(db);
        db.exec("INSERT INTO t VALUES (2)");
        EXPECT_TRUE(db.in_transaction());
        throw std::runtime_error("something went wrong");
      },
      std::runtime_error);
  EXPECT_EQ(count(db, "t"), 1);
  EXPECT_FALSE(db.in_transaction());

  {  // no commit, no exception: rolled back too
    Transaction tx(db);
    db.exec("INSERT INTO t VALUES (3)");
  }
  EXPECT_EQ(count(db, "t"), 1);
}

TEST(Transaction, IsImmediate) {
  TempDb file;
  Database a(file.path());
  a.exec("CREATE TABLE t (x)");
  Database b(file.path());
  sqlite3_busy_timeout(b.handle(), 0);  // fail at once instead of waiting 10 s
  Transaction tx(a);                    // holds the write lock from here on
  try {
    Transaction other(b);
    FAIL() << "a second writer got the lock";
  } catch (const StoreError& e) {
    EXPECT_NE(std::string(e.what()).find("locked"), std::string::npos) << e.what();
  }
  EXPECT_EQ(count(b, "t"), 0);  // reading still works (WAL)
  tx.commit();
  Transaction now_free(b);
  now_free.commit();
}

TEST(Codec, Crc32KnownValues) {
  EXPECT_EQ(crc32("123456789", 9), 0xCBF43926u);  // the standard check value
  EXPECT_EQ(crc32("", 0), 0u);
  EXPECT_EQ(crc32("The quick brown fox jumps over the lazy dog", 43), 0x414FA339u);
}

TEST(Codec, LittleEndianFloats) {
  const auto bytes = encode_f64le({1.0, -2.5});
  ASSERT_EQ(bytes.size(), 16u);
  EXPECT_EQ(bytes[7], 0x3F);  // 1.0 = 0x3FF0000000000000, most significant byte last
  EXPECT_EQ(bytes[6], 0xF0);
  EXPECT_EQ(bytes[0], 0x00);
  EXPECT_EQ(decode_f64le(bytes, "test"), (std::vector<double>{1.0, -2.5}));
  const auto f = encode_f32le({1.0f});
  EXPECT_EQ(f, (std::vector<std::uint8_t>{0x00, 0x00, 0x80, 0x3F}));
  EXPECT_EQ(decode_f32le(f, "test"), (std::vector<float>{1.0f}));
  EXPECT_TRUE(decode_f64le({}, "test").empty());
  EXPECT_THROW(decode_f64le({1, 2, 3}, "test"), StoreError);
}

}  // namespace
}  // namespace pipeflow::db
