// The results store: schema migrations, campaigns and runs, the run lifecycle, atomic finish,
// checkpoints, the per-campaign table, read-only queries and a reader beside a writer.
// Merging is tested in merge_test.cpp.
#include "db/store.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <fstream>
#include <limits>
#include <regex>
#include <thread>
#include <type_traits>

#include "db/schema.hpp"
#include "db/sqlite.hpp"
#include "temp_db.hpp"

namespace pipeflow::db {
namespace {

using testing::TempDb;

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

/// The message of the StoreError that `f` throws ("" if it throws none).
template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const StoreError& e) {
    return e.what();
  }
  return "";
}

Store::NewRun new_run(const std::string& id, double restitution, const std::string& law = "\"brilliantov\"") {
  return {id, R"({"material":{"restitution":)" + std::to_string(restitution) + "}}",
          {{"material.restitution", std::to_string(restitution)}, {"contact.law", law}}};
}

const std::vector<std::string> kAxes = {"material.restitution", "contact.law"};

/// A store with campaign "c1" of runs r1, r2, r3.
struct StoreTest : ::testing::Test {
  TempDb file;
  Store store = Store::open(file.path(), {.create = true});
  void SetUp() override {
    store.register_campaign("c1", R"({"name":"c1"})", kAxes,
                            {new_run("r1", 0.1), new_run("r2", 0.5), new_run("r3", 0.9)});
  }
  RunResults results() const {
    RunResults r;
    r.scalars = {{"mass_flux_mean", 1.25}, {"mass_flux_stderr", 0.05}};
    r.series = {{"time", {0.0, 0.1, 0.2}}, {"mass_flux", {1.0, 1.5, 1.25}}};
    SpaceTimeMap m;
    m.name = "density_s0";
    m.rows = 2;
    m.cols = 3;
    m.t0 = 0.0;
    m.dt = 0.1;
    m.z0 = 0.005;
    m.dz = 0.01;
    m.data = {1, 2, 3, 4, 5, 6.5f};
    r.maps = {m};
    r.stop_reason = "duration";
    r.wall_seconds = 12.5;
    r.engine_version = "0.1.0";
    return r;
  }
  std::int64_t rows(const std::string& sql) const {
    const Table t = store.query(sql);
    return std::get<std::int64_t>(t.rows.at(0).at(0));
  }
};

// ------------------------------------------------------------------------------- migrations

TEST(Schema, FreshFileIsAtTheLatestVersionAndReopeningAppliesNothing) {
  TempDb file;
  {
    Store store = Store::open(file.path(), {.create = true});
    EXPECT_EQ(store.schema_version(), 2);
    EXPECT_EQ(store.schema_version(), latest_schema_version());
    store.register_campaign("c", "{}", {}, {{"r", "{}", {}}});
  }
  {
    Database raw(file.path(), SQLITE_OPEN_READWRITE);
    EXPECT_EQ(user_version(raw), 2);
    EXPECT_EQ(apply_migrations(raw, migrations()), 0);  // nothing left to do
    Statement app(raw, "PRAGMA application_id");
    ASSERT_TRUE(app.step());
    EXPECT_EQ(app.column_int64(0), kApplicationId);
  }
  {
    Store again = Store::open(file.path());
    EXPECT_EQ(again.schema_version(), latest_schema_version());
    EXPECT_EQ(again.campaigns(), std::vector<std::string>{"c"});
  }
  // Read-only with no other connection open (the WAL may have been checkpointed away).
  Reader reader = Reader::open(file.path());
  EXPECT_EQ(reader.schema_version(), latest_schema_version());
  EXPECT_EQ(reader.runs().size(), 1u);
}

TEST(Schema, FutureVersionIsRefused) {
  TempDb file;
  { Store store = Store::open(file.path(), {.create = true}); }
  {
    Database raw(file.path(), SQLITE_OPEN_READWRITE);
    raw.exec("PRAGMA user_version = 99");
  }
  for (const std::string& message : {error_of([&] { Store::open(file.path()); }),
                                      error_of([&] { Reader::open(file.path()); })}) {
    EXPECT_TRUE(contains(message, file.path())) << message;
    EXPECT_TRUE(contains(message, "schema version 99")) << message;
    EXPECT_TRUE(contains(message, "newer")) << message;
  }
}

TEST(Schema, AFailedMigrationLeavesTheFileAsItWas) {
  TempDb file;
  { Store store = Store::open(file.path(), {.create = true}); }
  Database raw(file.path(), SQLITE_OPEN_READWRITE);
  auto list = migrations();
  const int next = latest_schema_version() + 1;
  list.push_back({next, "broken", "CREATE TABLE extra (x); CREATE TABLE extra (x);"});
  const std::string message = error_of([&] { apply_migrations(raw, list); });
  EXPECT_TRUE(contains(message, "schema version " + std::to_string(next))) << message;
  EXPECT_TRUE(contains(message, "already exists")) << message;
  EXPECT_EQ(user_version(raw), next - 1);
  Statement extra(raw, "SELECT count(*) FROM sqlite_schema WHERE name = 'extra'");
  ASSERT_TRUE(extra.step());
  EXPECT_EQ(extra.column_int64(0), 0);

  list.back() = {next, "works", "CREATE TABLE extra (x);"};
  EXPECT_EQ(apply_migrations(raw, list), 1);
  EXPECT_EQ(user_version(raw), next);
  EXPECT_EQ(apply_migrations(raw, list), 0);
}

/// A file as version 1 left it: no point_results view, user_version 1.
void make_version_1(const std::string& path) {
  Database raw(path, SQLITE_OPEN_READWRITE);
  raw.exec("DROP VIEW point_results; PRAGMA user_version = 1;");
}

/// A new file holding campaign "c" with one done run of seed `seed` and mass_flux_mean = flux.
void one_done_run(const std::string& path, const std::string& run_id, int seed, double flux) {
  Store store = Store::open(path, {.create = true});
  store.register_campaign("c", "{}", {"initial.seed"}, {{run_id, "{}", {{"initial.seed", std::to_string(seed)}}}});
  ASSERT_TRUE(store.claim(run_id));
  RunResults r;
  r.scalars = {{"mass_flux_mean", flux}};
  store.finish(run_id, r);
}

TEST(Schema, AVersion1FileIsReadWithTheViewsItLacksAndMigratedOnAWrite) {
  TempDb file;
  one_done_run(file.path(), "r", 1, 2.0);
  make_version_1(file.path());
  {
    // A Reader changes nothing in the file: point_results is a TEMP view of its connection.
    const Reader reader = Reader::open(file.path());
    EXPECT_EQ(reader.schema_version(), 1);
    const Table t = reader.query("SELECT point, name, mean, stderr, n FROM point_results");
    ASSERT_EQ(t.rows.size(), 1U);
    EXPECT_EQ(t.rows[0][0], Value(std::string("{}")));
    EXPECT_EQ(t.rows[0][2], Value(2.0));
    EXPECT_EQ(t.rows[0][3], Value(nullptr));  // one seed: no standard error
    EXPECT_EQ(t.rows[0][4], Value(std::int64_t{1}));
  }
  Database raw(file.path(), SQLITE_OPEN_READONLY);
  EXPECT_EQ(user_version(raw), 1);
  Statement views(raw, "SELECT count(*) FROM sqlite_schema WHERE name = 'point_results'");
  ASSERT_TRUE(views.step());
  EXPECT_EQ(views.column_int64(0), 0);
  // A write opens it read-write and migrates it; a version-1 shard merges into a version-2 file.
  TempDb shard("shard");
  one_done_run(shard.path(), "r2", 2, 4.0);
  make_version_1(shard.path());
  Store store = Store::open(file.path());
  EXPECT_EQ(store.schema_version(), 2);
  store.merge_from(shard.path());
  const Table t = store.query("SELECT mean, stderr, n FROM point_results WHERE name = 'mass_flux_mean'");
  ASSERT_EQ(t.rows.size(), 1U);
  EXPECT_EQ(t.rows[0][0], Value(3.0));
  // Two seeds 2 and 4: s = sqrt(2), standard error s / sqrt(2) = 1.
  EXPECT_NEAR(std::get<double>(t.rows[0][1]), 1.0, 1e-15);
  EXPECT_EQ(t.rows[0][2], Value(std::int64_t{2}));
}

TEST(Schema, RefusesWhatIsNotAResultsFile) {
  TempDb file;
  EXPECT_TRUE(contains(error_of([&] { Store::open(file.path()); }), "no such results file"));
  EXPECT_TRUE(contains(error_of([&] { Reader::open(file.path()); }), "no such results file"));
  EXPECT_FALSE(std::filesystem::exists(file.path()));  // neither created it
  {
    Database empty(file.path());  // an SQLite file with nothing in it
  }
  EXPECT_TRUE(contains(error_of([&] { Store::open(file.path()); }), "empty, no schema"));
  EXPECT_TRUE(contains(error_of([&] { Reader::open(file.path()); }), "empty, no schema"));
  std::filesystem::remove(file.path());
  {
    Database other(file.path());
    other.exec("CREATE TABLE something_else (x)");
  }
  EXPECT_TRUE(contains(error_of([&] { Store::open(file.path(), {.create = true}); }), "not a pipeflow results file"));
  EXPECT_TRUE(contains(error_of([&] { Reader::open(file.path()); }), "not a pipeflow results file"));
  TempDb text("text");  // a second file: the same name as `file` would remove it
  std::ofstream(text.path()) << "this is not a database, just a text file that is long enough to "
                                "look like a header page to nobody";
  for (const std::string& message : {error_of([&] { Store::open(text.path()); }),
                                      error_of([&] { Reader::open(text.path()); })}) {
    EXPECT_TRUE(contains(message, text.path())) << message;
    EXPECT_TRUE(contains(message, "not a database")) << message;
  }
}

// -------------------------------------------------------------------------------- campaigns

TEST_F(StoreTest, RegisterCampaignIsIdempotent) {
  ASSERT_TRUE(store.claim("r1"));
  store.register_campaign("c1", R"({"name":"c1","v":2})", kAxes,
                          {new_run("r1", 0.1), new_run("r2", 0.5), new_run("r3", 0.9)});
  EXPECT_EQ(store.campaigns(), std::vector<std::string>{"c1"});
  EXPECT_EQ(store.campaign_spec("c1"), R"({"name":"c1","v":2})");
  EXPECT_EQ(store.campaign_axes("c1"), kAxes);
  const auto runs = store.runs("c1");
  ASSERT_EQ(runs.size(), 3u);
  EXPECT_EQ(runs[0].run_id, "r1");
  EXPECT_EQ(runs[0].state, kRunning);  // an existing run is kept as it is
  EXPECT_EQ(runs[0].attempts, 1);
  EXPECT_EQ(runs[1].state, kPending);
  EXPECT_EQ(rows("SELECT count(*) FROM runs"), 3);
  EXPECT_EQ(rows("SELECT count(*) FROM campaign_runs"), 3);
  EXPECT_FALSE(store.campaign_spec("nope").has_value());
}

TEST_F(StoreTest, RunsAreSharedBetweenCampaigns) {
  store.register_campaign("c2", "{}", {"material.restitution"}, {new_run("r3", 0.9), new_run("r4", 1.0)});
  EXPECT_EQ(rows("SELECT count(*) FROM runs"), 4);
  ASSERT_TRUE(store.claim("r3"));
  store.finish("r3", results());

  const auto counts = store.counts();
  ASSERT_EQ(counts.size(), 2u);
  EXPECT_EQ(counts[0].campaign, "c1");
  EXPECT_EQ(counts[0].pending, 2);
  EXPECT_EQ(counts[0].done, 1);
  EXPECT_EQ(counts[1].campaign, "c2");
  EXPECT_EQ(counts[1].pending, 1);
  EXPECT_EQ(counts[1].done, 1);
  EXPECT_EQ(store.runs("c2", kDone).size(), 1u);
  EXPECT_EQ(store.runs("", kPending).size(), 3u);
  EXPECT_EQ(store.runs().size(), 4u);
  EXPECT_THROW(store.runs("", "bogus"), StoreError);

  const Table status = store.query("SELECT campaign, state, count FROM campaign_status ORDER BY campaign, state");
  ASSERT_EQ(status.rows.size(), 4u);  // c1 done, c1 pending, c2 done, c2 pending
  EXPECT_EQ(std::get<std::string>(status.rows[0][1]), "done");
  EXPECT_EQ(std::get<std::int64_t>(status.rows[1][2]), 2);
}

TEST_F(StoreTest, GridValuesRoundTrip) {
  store.register_campaign("c3", "{}", {"a", "b", "c", "d"},
                          {{"r9", "{}", {{"a", "0.30000000000000004"}, {"b", "\"text\""}, {"c", "[1,2]"}, {"d", "true"}}}});
  // The typed wide form.
  const Table t = store.campaign_table("c3");
  EXPECT_EQ(t.columns, (std::vector<std::string>{"run_id", "a", "b", "c", "d", "state"}));
  ASSERT_EQ(t.rows.size(), 1u);
  EXPECT_EQ(std::get<double>(t.rows[0][1]), 0.1 + 0.2);  // no digits lost
  EXPECT_EQ(std::get<std::string>(t.rows[0][2]), "text");
  EXPECT_EQ(std::get<std::string>(t.rows[0][3]), "[1,2]");
  EXPECT_EQ(std::get<std::int64_t>(t.rows[0][4]), 1);
  // The stored JSON object itself, as a reader with SQL sees it.
  const Table raw = store.query(
      "SELECT json_extract(grid_json, '$.a'), json_extract(grid_json, '$.b'), json_extract(grid_json, '$.c'), "
      "json_type(grid_json, '$.c'), json_type(grid_json, '$.d'), "
      "(SELECT count(*) FROM campaign_grid AS g WHERE g.campaign = cr.campaign AND g.run_id = cr.run_id) "
      "FROM campaign_runs AS cr WHERE campaign = 'c3' AND run_id = 'r9'");
  ASSERT_EQ(raw.rows.size(), 1u);
  EXPECT_EQ(std::get<double>(raw.rows[0][0]), 0.1 + 0.2);
  EXPECT_EQ(std::get<std::string>(raw.rows[0][1]), "text");
  EXPECT_EQ(std::get<std::string>(raw.rows[0][2]), "[1,2]");
  EXPECT_EQ(std::get<std::string>(raw.rows[0][3]), "array");
  EXPECT_EQ(std::get<std::string>(raw.rows[0][4]), "true");
  EXPECT_EQ(std::get<std::int64_t>(raw.rows[0][5]), 4);
  EXPECT_EQ(rows("SELECT count(*) FROM campaign_runs WHERE campaign = 'c3' AND run_id = 'r1'"), 0);
  const std::string bad = error_of([&] {
    store.register_campaign("c4", "{}", {"a"}, {{"r10", "{}", {{"a", "not json"}}}});
  });
  EXPECT_TRUE(contains(bad, "grid value of 'a'")) << bad;
  EXPECT_TRUE(store.campaign_spec("c4") == std::nullopt);  // nothing registered
}

TEST_F(StoreTest, RunsPerLevelCountsRunsAndDoneRunsPerValueOfAnAxis) {
  // A name with a quote and an axis with a dot: both reach SQL as bound values, not as text.
  const std::string name = "it's";
  const std::vector<std::string> axes = {"refine_round", "pipe.aspect_ratio"};
  auto run = [](const std::string& id, int round, int aspect) {
    return Store::NewRun{id, "{}", {{"refine_round", std::to_string(round)}, {"pipe.aspect_ratio", std::to_string(aspect)}}};
  };
  store.register_campaign(name, "{}", axes, {run("r5", 1, 4), run("r6", 0, 6), run("r7", 0, 4)});
  ASSERT_TRUE(store.claim("r6"));
  store.finish("r6", results());
  EXPECT_EQ(store.runs_per_level(name, "refine_round"), (std::vector<LevelCounts>{{0, 2, 1}, {1, 1, 0}}));
  EXPECT_EQ(store.runs_per_level(name, "pipe.aspect_ratio"), (std::vector<LevelCounts>{{4, 2, 0}, {6, 1, 1}}));
  EXPECT_TRUE(store.runs_per_level("c1", "refine_round").empty());  // c1 has no such axis
  EXPECT_TRUE(store.runs_per_level("nope", "refine_round").empty());
}

// ------------------------------------------------------------------------------ lifecycle

TEST_F(StoreTest, ClaimIsExclusive) {
  Store other = Store::open(file.path());
  EXPECT_TRUE(store.claim("r1"));
  EXPECT_FALSE(other.claim("r1"));
  EXPECT_FALSE(store.claim("r1"));
  const auto run = other.run("r1");
  ASSERT_TRUE(run);
  EXPECT_EQ(run->state, kRunning);
  EXPECT_EQ(run->attempts, 1);
  EXPECT_TRUE(std::regex_match(run->started_at, std::regex(R"(\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d\.\d{3}Z)")))
      << run->started_at;
  EXPECT_TRUE(run->finished_at.empty());
  EXPECT_TRUE(contains(error_of([&] { store.claim("nope"); }), "no run 'nope'"));
}

TEST_F(StoreTest, ReleaseGivesTheAttemptBack) {
  ASSERT_TRUE(store.claim("r1"));
  store.release("r1");
  const RunInfo r = *store.run("r1");
  EXPECT_EQ(r.state, kPending);
  EXPECT_EQ(r.attempts, 0);  // an interruption is not a failed attempt
  store.release("r2");       // not running: nothing happens
  EXPECT_EQ(store.run("r2")->state, kPending);
}

TEST_F(StoreTest, InterruptKeepsTheCheckpointAndGivesTheAttemptBackTogether) {
  ASSERT_TRUE(store.claim("r1"));
  store.save_checkpoint("r1", 10, {1});
  store.save_checkpoint("r1", 20, {2});
  store.interrupt("r1", 30, {3, 3});
  const RunInfo r = *store.run("r1");
  EXPECT_EQ(r.state, kPending);
  EXPECT_EQ(r.attempts, 0);
  EXPECT_EQ(store.latest_checkpoint("r1")->step, 30);  // stored as save_checkpoint stores it
  EXPECT_EQ(store.latest_checkpoint("r1")->blob, (std::vector<std::uint8_t>{3, 3}));
  EXPECT_EQ(rows("SELECT count(*) FROM checkpoints WHERE run_id = 'r1'"), 2);
  // One transaction: when the state cannot be written, the checkpoint written before it is
  // rolled back too (a trigger refuses the update of the run, after the checkpoint's insert).
  ASSERT_TRUE(store.claim("r1"));
  {
    Database other(file.path());
    other.exec("CREATE TRIGGER refuse_update BEFORE UPDATE ON runs BEGIN SELECT RAISE(ABORT, 'refused'); END");
  }
  const std::string message = error_of([&] { store.interrupt("r1", 40, {4}); });
  EXPECT_TRUE(contains(message, "refused")) << message;
  {
    Database other(file.path());
    other.exec("DROP TRIGGER refuse_update");
  }
  EXPECT_EQ(store.run("r1")->state, kRunning);
  EXPECT_EQ(store.latest_checkpoint("r1")->step, 30);
  EXPECT_EQ(rows("SELECT count(*) FROM checkpoints WHERE run_id = 'r1' AND step = 40"), 0);
}

TEST_F(StoreTest, ReregisteringAnEditedSpecDropsRemovedPoints) {
  store.register_campaign("c2", R"({"name":"c2"})", kAxes, {new_run("r3", 0.9)});
  store.register_campaign("c1", R"({"name":"c1","edited":true})", kAxes, {new_run("r1", 0.1), new_run("r2", 0.5)});
  EXPECT_EQ(store.runs("c1").size(), 2u);
  EXPECT_EQ(store.runs("c2").size(), 1u);  // the shared run stays in the other campaign
  EXPECT_TRUE(store.run("r3").has_value());
  store.register_campaign("c1", R"({"name":"c1"})", kAxes,
                          {new_run("r1", 0.1), new_run("r2", 0.5), new_run("r3", 0.9)});
  EXPECT_EQ(store.runs("c1").size(), 3u);  // re-adding the point finds its run again
}

TEST(StoreConcurrency, ClaimsFromManyConnectionsNeverOverlap) {
  TempDb file;
  std::vector<Store::NewRun> list;
  for (int i = 0; i < 40; ++i) list.push_back({"run" + std::to_string(i), "{}", {}});
  Store::open(file.path(), {.create = true}).register_campaign("c", "{}", {}, list);

  std::atomic<int> claimed{0};
  std::vector<std::thread> workers;
  for (int w = 0; w < 4; ++w)
    workers.emplace_back([&] {
      Store mine = Store::open(file.path());
      for (const auto& r : list)
        if (mine.claim(r.run_id)) ++claimed;
    });
  for (auto& t : workers) t.join();
  EXPECT_EQ(claimed.load(), 40);
  Store check = Store::open(file.path());
  for (const auto& r : check.runs()) EXPECT_EQ(r.attempts, 1) << r.run_id;
}

TEST_F(StoreTest, FinishWritesEverythingAndDropsCheckpoints) {
  ASSERT_TRUE(store.claim("r1"));
  store.set_progress("r1", 0.4);
  EXPECT_DOUBLE_EQ(store.run("r1")->progress, 0.4);
  store.save_checkpoint("r1", 100, {1, 2, 3});
  RunResults r = results();
  r.scalars["undefined"] = std::numeric_limits<double>::quiet_NaN();
  store.finish("r1", r);

  const auto run = store.run("r1");
  ASSERT_TRUE(run);
  EXPECT_EQ(run->state, kDone);
  EXPECT_EQ(run->stop_reason, "duration");
  EXPECT_DOUBLE_EQ(run->wall_seconds, 12.5);
  EXPECT_EQ(run->engine_version, "0.1.0");
  EXPECT_DOUBLE_EQ(run->progress, 1.0);
  EXPECT_FALSE(run->finished_at.empty());
  EXPECT_FALSE(store.latest_checkpoint("r1").has_value());

  const auto scalars = store.scalars("r1");
  ASSERT_EQ(scalars.size(), 3u);
  EXPECT_DOUBLE_EQ(scalars.at("mass_flux_mean"), 1.25);
  EXPECT_TRUE(std::isnan(scalars.at("undefined")));

  const auto series = store.series("r1");
  ASSERT_EQ(series.size(), 2u);
  EXPECT_EQ(series[0].name, "time");  // in the order given
  EXPECT_EQ(series[1].values, (std::vector<double>{1.0, 1.5, 1.25}));

  const auto maps = store.maps("r1");
  ASSERT_EQ(maps.size(), 1u);
  EXPECT_EQ(maps[0].name, "density_s0");
  EXPECT_EQ(maps[0].rows, 2);
  EXPECT_EQ(maps[0].cols, 3);
  EXPECT_DOUBLE_EQ(maps[0].dz, 0.01);
  EXPECT_EQ(maps[0].data, (std::vector<float>{1, 2, 3, 4, 5, 6.5f}));

  EXPECT_TRUE(contains(error_of([&] { store.finish("r1", results()); }), "not running"));
  EXPECT_TRUE(contains(error_of([&] { store.finish("r2", results()); }), "pending, not running"));
}

TEST_F(StoreTest, PutScalarsReplacesNamedResultsOfDoneRunsOnly) {
  EXPECT_TRUE(contains(error_of([&] { store.put_scalars("r1", {{"vfd", 0.5}}); }), "pending, not done"));
  EXPECT_TRUE(contains(error_of([&] { store.put_scalars("nope", {{"vfd", 0.5}}); }), "nope"));
  ASSERT_TRUE(store.claim("r1"));
  store.finish("r1", results());
  const auto before = store.scalars("r1");
  store.put_scalars("r1", {{"vfd", 0.5}, {"wave_speed", std::numeric_limits<double>::quiet_NaN()}});
  store.put_scalars("r1", {{"vfd", 0.25}});  // idempotent replace
  const auto after = store.scalars("r1");
  EXPECT_EQ(after.size(), before.size() + 2);
  EXPECT_DOUBLE_EQ(after.at("vfd"), 0.25);
  EXPECT_TRUE(std::isnan(after.at("wave_speed")));
  for (const auto& [k, v] : before) EXPECT_EQ(after.at(k), v) << k;
}

TEST_F(StoreTest, FinishIsAllOrNothing) {
  ASSERT_TRUE(store.claim("r1"));
  store.save_checkpoint("r1", 100, {1, 2, 3});
  RunResults r = results();
  r.series.push_back({"time", {9, 9, 9}});  // a second "time": violates PRIMARY KEY (run_id, name)
  const std::string message = error_of([&] { store.finish("r1", r); });
  EXPECT_TRUE(contains(message, "UNIQUE constraint failed: series.run_id, series.name")) << message;
  EXPECT_TRUE(contains(message, "nothing was written")) << message;

  EXPECT_EQ(store.run("r1")->state, kRunning);
  EXPECT_TRUE(store.scalars("r1").empty());  // written before the failing insert, rolled back
  EXPECT_TRUE(store.series("r1").empty());
  EXPECT_TRUE(store.maps("r1").empty());
  EXPECT_TRUE(store.latest_checkpoint("r1").has_value());

  RunResults ragged = results();
  ragged.series[1].values.pop_back();
  EXPECT_TRUE(contains(error_of([&] { store.finish("r1", ragged); }), "same length"));
  RunResults bad_map = results();
  bad_map.maps[0].data.pop_back();
  EXPECT_TRUE(contains(error_of([&] { store.finish("r1", bad_map); }), "2 x 3 but has 5 values"));
  EXPECT_EQ(store.run("r1")->state, kRunning);

  store.finish("r1", results());  // and a good one still goes through
  EXPECT_EQ(store.run("r1")->state, kDone);
}

TEST_F(StoreTest, FailAndRequeue) {
  ASSERT_TRUE(store.claim("r1"));
  store.save_checkpoint("r1", 50, {7});
  store.fail("r1", "NaN in positions at step 51");
  auto run = store.run("r1");
  EXPECT_EQ(run->state, kFailed);
  EXPECT_EQ(run->error, "NaN in positions at step 51");
  EXPECT_TRUE(store.latest_checkpoint("r1").has_value());  // kept for the retry
  EXPECT_TRUE(contains(error_of([&] { store.fail("r1", "again"); }), "failed, not running"));

  EXPECT_EQ(store.requeue_failed(1), 0);  // attempts (1) not below 1
  EXPECT_EQ(store.requeue_failed(2, "other campaign"), 0);
  EXPECT_EQ(store.requeue_failed(2, "c1"), 1);
  EXPECT_EQ(store.run("r1")->state, kPending);
  ASSERT_TRUE(store.claim("r1"));
  EXPECT_EQ(store.run("r1")->attempts, 2);
  store.fail("r1", "again");
  EXPECT_EQ(store.requeue_failed(2), 0);

  ASSERT_TRUE(store.claim("r2"));
  ASSERT_TRUE(store.claim("r3"));
  EXPECT_EQ(store.requeue_running("other campaign"), 0);
  EXPECT_EQ(store.requeue_running("c1"), 2);
  EXPECT_EQ(store.runs("c1", kPending).size(), 2u);
  EXPECT_EQ(store.requeue_running(), 0);

  ASSERT_TRUE(store.claim("r2"));
  store.set_progress("r2", 1.7);  // clamped
  EXPECT_DOUBLE_EQ(store.run("r2")->progress, 1.0);
  store.set_progress("r2", std::nan(""));
  EXPECT_DOUBLE_EQ(store.run("r2")->progress, 0.0);
  EXPECT_THROW(store.set_progress("nope", 0.5), StoreError);
}

// An attempt cut short by a killed process is not one of the run's retries. A run
// killed three times (left `running`, requeued by the next resume) that then fails once is
// still retried with max_attempts = 3.
TEST_F(StoreTest, AttemptsOfKilledProcessesAreGivenBack) {
  for (int kill = 0; kill < 3; ++kill) {
    {
      Store killed = Store::open(file.path());  // this process dies with r1 running
      ASSERT_TRUE(killed.claim("r1"));
      EXPECT_EQ(killed.run("r1")->attempts, 1);
    }
    EXPECT_EQ(store.requeue_running(), 1);  // the next resume
    const RunInfo r = *store.run("r1");
    EXPECT_EQ(r.state, kPending);
    EXPECT_EQ(r.attempts, 0) << "kill " << kill;
  }
  ASSERT_TRUE(store.claim("r1"));
  store.fail("r1", "NaN in positions");
  EXPECT_EQ(store.run("r1")->attempts, 1);
  EXPECT_EQ(store.requeue_failed(3), 1);
  EXPECT_EQ(store.run("r1")->state, kPending);

  // Failed attempts still count, and only they: fail, kill, fail uses up two of three.
  ASSERT_TRUE(store.claim("r1"));  // attempt 2 ...
  EXPECT_EQ(store.requeue_running(), 1);  // ... killed
  ASSERT_TRUE(store.claim("r1"));  // attempt 2 again
  store.fail("r1", "again");
  EXPECT_EQ(store.run("r1")->attempts, 2);
  EXPECT_EQ(store.requeue_failed(2), 0);
  EXPECT_EQ(store.requeue_failed(3), 1);

  // Only the campaign's own running runs, and never below zero (a run set running by hand).
  store.register_campaign("c2", "{}", {}, {{"other", "{}", {}}});
  ASSERT_TRUE(store.claim("other"));
  ASSERT_TRUE(store.claim("r2"));
  {
    Database raw(file.path(), SQLITE_OPEN_READWRITE);
    raw.exec("UPDATE runs SET state = 'running', attempts = 0 WHERE run_id = 'r3'");
  }
  EXPECT_EQ(store.requeue_running("c1"), 2);
  EXPECT_EQ(store.run("r2")->attempts, 0);
  EXPECT_EQ(store.run("r3")->attempts, 0);
  EXPECT_EQ(store.run("other")->state, kRunning);
  EXPECT_EQ(store.run("other")->attempts, 1);
}

// ----------------------------------------------------------------------------- checkpoints

TEST_F(StoreTest, CheckpointsKeepTheNewestTwo) {
  ASSERT_TRUE(store.claim("r1"));
  EXPECT_FALSE(store.latest_checkpoint("r1").has_value());
  store.save_checkpoint("r1", 10, {1});
  store.save_checkpoint("r1", 20, {2, 2});
  store.save_checkpoint("r1", 30, {3, 3, 3});
  EXPECT_EQ(rows("SELECT count(*) FROM checkpoints WHERE run_id = 'r1'"), 2);
  EXPECT_EQ(rows("SELECT min(step) FROM checkpoints"), 20);
  std::string warning = "stale";
  const auto cp = store.latest_checkpoint("r1", &warning);
  ASSERT_TRUE(cp);
  EXPECT_EQ(cp->step, 30);
  EXPECT_EQ(cp->blob, (std::vector<std::uint8_t>{3, 3, 3}));
  EXPECT_TRUE(warning.empty());

  store.save_checkpoint("r1", 30, {4});  // the same step again replaces it
  EXPECT_EQ(rows("SELECT count(*) FROM checkpoints"), 2);
  EXPECT_EQ(store.latest_checkpoint("r1")->blob, std::vector<std::uint8_t>{4});

  store.save_checkpoint("r1", 0, {});  // empty blob, lower step: newest means saved last
  EXPECT_EQ(store.latest_checkpoint("r1")->step, 0);
  EXPECT_TRUE(store.latest_checkpoint("r1")->blob.empty());
  EXPECT_EQ(rows("SELECT count(*) FROM checkpoint_info WHERE run_id = 'r1'"), 2);
}

TEST_F(StoreTest, CorruptCheckpointFallsBackToTheOlderOne) {
  ASSERT_TRUE(store.claim("r1"));
  std::vector<std::uint8_t> older(1000), newer(1000);
  for (std::size_t i = 0; i < older.size(); ++i) {
    older[i] = static_cast<std::uint8_t>(i);
    newer[i] = static_cast<std::uint8_t>(i * 7);
  }
  store.save_checkpoint("r1", 100, older);
  store.save_checkpoint("r1", 200, newer);
  {
    Database raw(file.path(), SQLITE_OPEN_READWRITE);  // flip bits of one byte, the size unchanged
    raw.exec("UPDATE checkpoints SET data = substr(data, 1, 499) || x'FF' || substr(data, 501) "
             "WHERE run_id = 'r1' AND step = 200");
  }
  std::string warning;
  const auto cp = store.latest_checkpoint("r1", &warning);
  ASSERT_TRUE(cp);
  EXPECT_EQ(cp->step, 100);
  EXPECT_EQ(cp->blob, older);
  EXPECT_TRUE(contains(warning, "step 200 is corrupt")) << warning;
  EXPECT_TRUE(contains(warning, "using the checkpoint at step 100")) << warning;
  EXPECT_EQ(store.latest_checkpoint("r1")->step, 100);  // no warning pointer: still fine

  {
    Database raw(file.path(), SQLITE_OPEN_READWRITE);
    raw.exec("UPDATE checkpoints SET data = zeroblob(length(data)) WHERE step = 100");
  }
  EXPECT_FALSE(store.latest_checkpoint("r1", &warning).has_value());
  EXPECT_TRUE(contains(warning, "no valid checkpoint left")) << warning;
}

// ---------------------------------------------------------------------------------- tables

TEST_F(StoreTest, CampaignTableHasGridStateAndSortedScalars) {
  ASSERT_TRUE(store.claim("r1"));
  store.finish("r1", results());
  ASSERT_TRUE(store.claim("r2"));
  RunResults other = results();
  other.scalars = {{"a_first", 3.0}, {"mass_flux_mean", 2.0}};
  store.finish("r2", other);

  const Table t = store.campaign_table("c1");
  EXPECT_EQ(t.columns, (std::vector<std::string>{"run_id", "material.restitution", "contact.law", "state",
                                                 "a_first", "mass_flux_mean", "mass_flux_stderr"}));
  ASSERT_EQ(t.rows.size(), 3u);
  EXPECT_EQ(std::get<std::string>(t.rows[0][0]), "r1");
  EXPECT_DOUBLE_EQ(std::get<double>(t.rows[0][1]), 0.1);
  EXPECT_EQ(std::get<std::string>(t.rows[0][2]), "brilliantov");
  EXPECT_EQ(std::get<std::string>(t.rows[0][3]), "done");
  EXPECT_TRUE(std::holds_alternative<std::nullptr_t>(t.rows[0][4]));  // r1 has no a_first
  EXPECT_DOUBLE_EQ(std::get<double>(t.rows[0][5]), 1.25);
  EXPECT_DOUBLE_EQ(std::get<double>(t.rows[1][4]), 3.0);
  EXPECT_TRUE(std::holds_alternative<std::nullptr_t>(t.rows[1][6]));
  EXPECT_EQ(std::get<std::string>(t.rows[2][3]), "pending");
  EXPECT_TRUE(std::holds_alternative<std::nullptr_t>(t.rows[2][5]));

  store.register_campaign("c5", "{}", {"x", "y"},
                          {{"r1", "{}", {{"x", "{\"k\":[1,2]}"}, {"y", "3"}}}});
  const Table u = store.campaign_table("c5");
  ASSERT_EQ(u.rows.size(), 1u);
  EXPECT_EQ(std::get<std::string>(u.rows[0][1]), "{\"k\":[1,2]}");  // objects as JSON text
  EXPECT_DOUBLE_EQ(std::get<double>(u.rows[0][2]), 3.0);           // integers as double too
  EXPECT_THROW(store.campaign_table("nope"), StoreError);

  const Table results_view = store.query(
      "SELECT name, value FROM run_results WHERE run_id = 'r2' ORDER BY name");
  ASSERT_EQ(results_view.rows.size(), 2u);
  EXPECT_EQ(std::get<std::string>(results_view.rows[0][0]), "a_first");
  const Table grid = store.query(
      "SELECT path, value FROM campaign_grid WHERE campaign = 'c1' AND run_id = 'r2' ORDER BY path");
  ASSERT_EQ(grid.rows.size(), 2u);
  EXPECT_EQ(std::get<std::string>(grid.rows[0][1]), "brilliantov");
  EXPECT_DOUBLE_EQ(std::get<double>(grid.rows[1][1]), 0.5);
}

TEST_F(StoreTest, QueryRefusesAnythingButReading) {
  for (const char* sql : {"INSERT INTO runs (run_id, params_json, created_at) VALUES ('x', '{}', '')",
                          "UPDATE runs SET state = 'done'", "DELETE FROM runs", "DROP TABLE results",
                          "CREATE TABLE t (x)", "BEGIN", "COMMIT", "SAVEPOINT s",
                          "ATTACH DATABASE 'other.db' AS other", "PRAGMA user_version = 5",
                          "PRAGMA foreign_keys = OFF", "PRAGMA journal_mode = DELETE", "VACUUM",
                          "WITH x AS (SELECT 1) DELETE FROM runs", "REINDEX", "ANALYZE",
                          // the authorizer lets SQLite's own sqlite_master updates of a
                          // table-valued function through; none of these writes
                          "UPDATE sqlite_master SET sql = ''", "PRAGMA writable_schema = ON",
                          "DELETE FROM runs WHERE run_id IN (SELECT value FROM json_each('[\"r1\"]'))",
                          "INSERT INTO results SELECT 'r1', key, value FROM json_each('{\"a\": 1}')",
                          "CREATE VIRTUAL TABLE j USING json_each('[1]')"}) {
    const std::string message = error_of([&] { store.query(sql); });
    EXPECT_TRUE(contains(message, "query refused")) << sql << " -> " << message;
    EXPECT_TRUE(contains(message, "read-only")) << message;
    EXPECT_THROW(store.query(sql), QueryRefused) << sql;
  }
  for (const char* sql : {"SELECT 1; DELETE FROM runs", "SELECT 1; SELECT 2", "", "  -- only a comment"}) {
    const std::string message = error_of([&] { store.query(sql); });
    EXPECT_TRUE(contains(message, "not exactly one statement")) << sql << " -> " << message;
    EXPECT_THROW(store.query(sql), QueryRefused) << sql;
  }
  EXPECT_NO_THROW(store.query("SELECT 1; -- a comment after it is fine"));
  EXPECT_EQ(rows("SELECT count(*) FROM runs"), 3);  // nothing happened
  EXPECT_FALSE(std::filesystem::exists("other.db"));

  const Table t = store.query("SELECT run_id, attempts, progress, NULL AS missing, x'0102' AS b "
                              "FROM runs ORDER BY run_id LIMIT 1");
  EXPECT_EQ(t.columns, (std::vector<std::string>{"run_id", "attempts", "progress", "missing", "b"}));
  EXPECT_EQ(std::get<std::string>(t.rows[0][0]), "r1");
  EXPECT_EQ(std::get<std::int64_t>(t.rows[0][1]), 0);
  EXPECT_DOUBLE_EQ(std::get<double>(t.rows[0][2]), 0.0);
  EXPECT_TRUE(std::holds_alternative<std::nullptr_t>(t.rows[0][3]));
  EXPECT_EQ(std::get<std::string>(t.rows[0][4]), "<blob 2 bytes>");
  EXPECT_EQ(store.query("WITH x(n) AS (SELECT 1 UNION ALL SELECT n + 1 FROM x WHERE n < 5) "
                        "SELECT sum(n) FROM x")
                .rows[0][0],
            Value(std::int64_t{15}));
  EXPECT_EQ(store.query("PRAGMA user_version").rows[0][0], Value(std::int64_t{2}));
  // Table-valued functions that only read (they once failed with "vtable constructor failed").
  EXPECT_EQ(store.query("SELECT sum(value) FROM json_each('[1, 2, 3]')").rows[0][0], Value(std::int64_t{6}));
  EXPECT_EQ(store.query("SELECT count(*) FROM json_tree('{\"a\": [1, 2]}')").rows[0][0], Value(std::int64_t{4}));
  EXPECT_EQ(store.query("SELECT count(*) FROM pragma_table_info('runs')").rows[0][0], Value(std::int64_t{12}));
  EXPECT_EQ(store.query("SELECT count(*) FROM runs AS r, json_each(r.params_json) AS p").rows.size(), 1u);
  EXPECT_EQ(store.query("PRAGMA table_info(runs)").rows.size(), 12u);
  EXPECT_FALSE(store.query("EXPLAIN QUERY PLAN SELECT * FROM runs").rows.empty());
  // The connection still writes normally afterwards (no authorizer left behind).
  EXPECT_TRUE(store.claim("r1"));
}

/// The StoreError that `f` throws is a plain one, not a QueryRefused; returns its message.
template <class F>
std::string plain_error_of(F&& f) {
  try {
    f();
  } catch (const QueryRefused& e) {
    return std::string("QueryRefused: ") + e.what();
  } catch (const StoreError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST_F(StoreTest, QueryErrorsThatAreNotRefusalsStayPlainStoreErrors) {
  // A statement SQLite cannot compile or run is not refused: it is wrong.
  EXPECT_TRUE(contains(plain_error_of([&] { store.query("SELECT * FROM no_such_table"); }), "no such table"));
  EXPECT_TRUE(contains(plain_error_of([&] { store.query("SELEC 1"); }), "syntax error"));
  EXPECT_TRUE(contains(plain_error_of([&] { store.query("SELECT json('not json')"); }), "malformed JSON"));

  // A damaged file is an I/O problem of the file, not of the statement: overwrite the root page
  // of `runs` (no connection open, so the WAL has been checkpointed into the file) and read a
  // column that no index holds, so that the table itself is read.
  const std::int64_t root = rows("SELECT rootpage FROM sqlite_schema WHERE name = 'runs'");
  const std::int64_t page = rows("PRAGMA page_size");
  store = Store::open(":memory:", {.create = true});  // closes the file
  ASSERT_FALSE(std::filesystem::exists(file.path() + "-wal"));
  {
    std::fstream f(file.path(), std::ios::in | std::ios::out | std::ios::binary);
    f.seekp((root - 1) * page);
    const std::string garbage(static_cast<std::size_t>(page), '\x5a');
    f.write(garbage.data(), static_cast<std::streamsize>(garbage.size()));
  }
  const Reader reader = Reader::open(file.path());
  const std::string message = plain_error_of([&] { reader.query("SELECT params_json FROM runs"); });
  EXPECT_TRUE(contains(message, "malformed")) << message;
  EXPECT_FALSE(contains(message, "QueryRefused")) << message;
}

// --------------------------------------------------------------------------- concurrency

namespace {
/// A Reader whose connection's busy handler counts its calls and never retries: a lock the
/// reader had to wait for fails at once (SQLITE_BUSY) instead of after the busy timeout.
class CountingReader : public Reader {
 public:
  explicit CountingReader(Reader&& r) : Reader(std::move(r)) {
    sqlite3_busy_handler(db().handle(), [](void* calls, int) { return ++*static_cast<int*>(calls), 0; }, &calls_);
  }
  int busy_calls() const { return calls_; }

 private:
  int calls_ = 0;
};
}  // namespace

TEST_F(StoreTest, ReaderWorksWhileAWriterTransactionIsOpen) {
  Database writer(file.path(), SQLITE_OPEN_READWRITE);
  Transaction tx(writer);
  writer.exec("UPDATE runs SET state = 'running', attempts = 1 WHERE run_id = 'r1'");

  // Never blocked, whatever the machine's load: the busy handler is never called (a reader that
  // waited for the writer's lock would call it, and here fail at once).
  CountingReader reader(Reader::open(file.path()));
  const auto counts = reader.counts();
  const Table t = reader.query("SELECT state, count FROM campaign_status");
  EXPECT_EQ(reader.busy_calls(), 0) << "the reader waited for the writer";
  ASSERT_EQ(counts.size(), 1u);
  EXPECT_EQ(counts[0].pending, 3);  // the uncommitted change is not visible
  EXPECT_EQ(counts[0].running, 0);
  ASSERT_EQ(t.rows.size(), 1u);

  tx.commit();
  EXPECT_EQ(reader.counts()[0].running, 1);  // committed: now visible
  EXPECT_EQ(reader.run("r1")->state, kRunning);
}

// Read-only is the type: a Reader has no method that writes, and a Store, which is a Reader,
// cannot be moved into one (that would hide a writable connection behind the read-only type).
template <class Handle>
concept CanClaim = requires(Handle& h) { h.claim(std::string()); };
template <class Handle>
concept CanRegister = requires(Handle& h) { h.register_campaign("", "", {}, {}); };
template <class Handle>
concept CanMerge = requires(Handle& h) { h.merge_from(std::string()); };
static_assert(CanClaim<Store> && CanRegister<Store> && CanMerge<Store>);
static_assert(!CanClaim<Reader> && !CanRegister<Reader> && !CanMerge<Reader>);
static_assert(std::is_convertible_v<Store&, const Reader&>);
static_assert(!std::is_constructible_v<Reader, Store&&> && !std::is_assignable_v<Reader&, Store&&>);
static_assert(std::is_nothrow_move_constructible_v<Reader> && std::is_nothrow_move_constructible_v<Store>);

TEST_F(StoreTest, AStoreReadsThroughTheReaderInterface) {
  ASSERT_TRUE(store.claim("r1"));
  store.finish("r1", results());
  const Reader& as_reader = store;
  EXPECT_EQ(as_reader.runs("c1", kDone).size(), 1u);
  EXPECT_DOUBLE_EQ(as_reader.scalars("r1").at("mass_flux_mean"), 1.25);
  const Reader reader = Reader::open(file.path());  // and a second, read-only handle agrees
  EXPECT_EQ(reader.campaign_table("c1").rows, as_reader.campaign_table("c1").rows);
  EXPECT_THROW(reader.query("UPDATE runs SET state = 'pending'"), QueryRefused);
  EXPECT_EQ(reader.run("r1")->state, kDone);
}

TEST_F(StoreTest, StoreIsMovable) {
  Store moved = std::move(store);
  EXPECT_EQ(moved.path(), file.path());
  EXPECT_EQ(moved.campaigns().size(), 1u);
  store = std::move(moved);
  EXPECT_EQ(store.campaigns().size(), 1u);
}

}  // namespace
}  // namespace pipeflow::db
