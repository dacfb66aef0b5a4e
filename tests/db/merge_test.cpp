// Store::merge_from: shard files merged into one results file. Runs are matched by run_id; a run
// done in the source and not here takes its results from there, a run failed there with more
// attempts than here takes that failure, a run done here is never touched, missing campaigns,
// axes, runs and links are added, and merging again changes nothing.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "db/sqlite.hpp"
#include "db/store.hpp"
#include "temp_db.hpp"

namespace pipeflow::db {
namespace {

using testing::TempDb;
using Rows = std::vector<std::vector<Value>>;

const std::vector<std::string> kAxes = {"material.restitution"};

Store::NewRun new_run(const std::string& id, double restitution) {
  return {id, R"({"material":{"restitution":)" + std::to_string(restitution) + "}}",
          {{"material.restitution", std::to_string(restitution)}}};
}

/// Results that differ with `flux`, so that where a run's results came from can be told.
RunResults results(double flux) {
  RunResults r;
  r.scalars = {{"mass_flux_mean", flux}, {"mass_flux_stderr", flux / 10}};
  r.series = {{"time", {0.0, 0.1, 0.2}}, {"mass_flux", {flux, 2 * flux, 3 * flux}}};
  SpaceTimeMap m;
  m.name = "density_s0";
  m.rows = 1;
  m.cols = 2;
  m.t0 = 0.0;
  m.dt = 0.1;
  m.z0 = 0.005;
  m.dz = 0.01;
  m.data = {static_cast<float>(flux), 1.0f};
  r.maps = {m};
  r.stop_reason = "duration";
  r.wall_seconds = 10 * flux;
  r.engine_version = "v" + std::to_string(flux);
  return r;
}

void finish(Store& store, const std::string& run_id, double flux) {
  ASSERT_TRUE(store.claim(run_id));
  store.finish(run_id, results(flux));
}

Rows rows(const Reader& file, const std::string& sql) { return file.query(sql).rows; }

/// Everything a results file holds, table by table, blobs as hex, in a fixed order.
std::vector<Rows> everything(const Reader& file) {
  std::vector<Rows> tables;
  for (const char* sql :
       {"SELECT * FROM campaigns ORDER BY name", "SELECT * FROM campaign_axes ORDER BY campaign, position",
        "SELECT * FROM runs ORDER BY run_id", "SELECT * FROM campaign_runs ORDER BY campaign, run_id",
        "SELECT * FROM results ORDER BY run_id, name",
        "SELECT run_id, name, position, length, hex(data) FROM series ORDER BY run_id, name",
        "SELECT run_id, name, rows, cols, t0, dt, z0, dz, hex(data) FROM maps ORDER BY run_id, name",
        "SELECT run_id, step, checksum, hex(data) FROM checkpoints ORDER BY run_id, step"})
    tables.push_back(rows(file, sql));
  return tables;
}

/// A run's results, series and maps (blobs as hex) and the columns of its row that `finish` sets.
std::vector<Rows> results_of(const Reader& file, const std::string& run_id) {
  const std::string id = "'" + run_id + "'";
  return {rows(file, "SELECT name, value FROM results WHERE run_id = " + id + " ORDER BY name"),
          rows(file, "SELECT name, position, length, hex(data) FROM series WHERE run_id = " + id + " ORDER BY name"),
          rows(file, "SELECT name, rows, cols, t0, dt, z0, dz, hex(data) FROM maps WHERE run_id = " + id +
                         " ORDER BY name"),
          rows(file, "SELECT state, attempts, error, stop_reason, progress, wall_seconds, engine_version, "
                     "started_at, finished_at FROM runs WHERE run_id = " + id)};
}

/// The names of the databases open on the file's connection.
std::vector<std::string> attached(const Reader& file) {
  std::vector<std::string> names;
  for (const auto& row : rows(file, "PRAGMA database_list")) names.push_back(std::get<std::string>(row.at(1)));
  return names;
}

std::int64_t count(const Reader& file, const std::string& sql) { return std::get<std::int64_t>(rows(file, sql).at(0).at(0)); }

/// A shard (`source`) and the file it is merged into (`target`).
struct MergeTest : ::testing::Test {
  TempDb source_file{"source"}, target_file{"target"};
  Store source = Store::open(source_file.path(), {.create = true});
  Store target = Store::open(target_file.path(), {.create = true});
};

TEST_F(MergeTest, AddsCampaignsAxesRunsAndLinks) {
  source.register_campaign("c", R"({"name":"c"})", kAxes,
                           {new_run("s1", 0.1), new_run("s2", 0.2), new_run("s3", 0.3), new_run("s4", 0.4)});
  finish(source, "s1", 1.5);
  ASSERT_TRUE(source.claim("s3"));
  source.save_checkpoint("s3", 10, {1, 2});
  source.fail("s3", "NaN in positions");
  ASSERT_TRUE(source.claim("s4"));
  source.set_progress("s4", 0.5);
  source.save_checkpoint("s4", 20, {3});

  const Store::MergeReport report = target.merge_from(source_file.path());
  EXPECT_EQ(report.runs_added, 4);
  EXPECT_EQ(report.results_copied, 1);  // s1, the only done run

  EXPECT_EQ(target.campaigns(), std::vector<std::string>{"c"});
  EXPECT_EQ(target.campaign_spec("c"), R"({"name":"c"})");
  EXPECT_EQ(target.campaign_axes("c"), kAxes);
  EXPECT_EQ(rows(target, "SELECT * FROM campaigns"), rows(source, "SELECT * FROM campaigns"));  // timestamps too
  const std::string links = "SELECT campaign, run_id, position, grid_json FROM campaign_runs ORDER BY run_id";
  EXPECT_EQ(rows(target, links), rows(source, links));
  EXPECT_EQ(rows(target, "SELECT run_id, params_json, created_at FROM runs ORDER BY run_id"),
            rows(source, "SELECT run_id, params_json, created_at FROM runs ORDER BY run_id"));

  // The done run arrives with its results; the failed one with its attempts and error (a round
  // of refinement decided from this file must see it as the shard did); the unfinished ones as
  // fresh pending runs: no attempts, progress or checkpoints of another file's unfinished work.
  EXPECT_EQ(results_of(target, "s1"), results_of(source, "s1"));
  for (const char* id : {"s2", "s4"}) {
    const RunInfo r = *target.run(id);
    EXPECT_EQ(r.state, kPending) << id;
    EXPECT_EQ(r.attempts, 0) << id;
    EXPECT_EQ(r.error, "") << id;
    EXPECT_EQ(r.progress, 0.0) << id;
  }
  const RunInfo failed = *target.run("s3");
  EXPECT_EQ(failed.state, kFailed);
  EXPECT_EQ(failed.attempts, 1);
  EXPECT_EQ(failed.error, "NaN in positions");
  EXPECT_EQ(failed.progress, 0.0);
  EXPECT_EQ(count(target, "SELECT count(*) FROM checkpoints"), 0);
  EXPECT_EQ(count(target, "SELECT count(*) FROM results WHERE run_id <> 's1'"), 0);
  EXPECT_EQ(target.counts().at(0).pending, 2);
  EXPECT_EQ(target.counts().at(0).failed, 1);
  EXPECT_EQ(target.counts().at(0).done, 1);
}

/// Fails `run_id` in `file` until it has `attempts` attempts.
void fail_times(Store& file, const std::string& run_id, int attempts) {
  for (int k = 0; k < attempts; ++k) {
    if (k > 0) file.requeue_failed(attempts);
    ASSERT_TRUE(file.claim(run_id));
    file.fail(run_id, "diverged " + std::to_string(k + 1));
  }
}

TEST_F(MergeTest, TakesAFailureWithMoreAttemptsThanHereAndKeepsAFailureWithMore) {
  const std::vector<Store::NewRun> runs = {new_run("r1", 0.1), new_run("r2", 0.2), new_run("r3", 0.3)};
  for (Store* file : {&source, &target}) file->register_campaign("c", "{}", kAxes, runs);
  fail_times(source, "r1", 3);  // pending here: takes the failure
  fail_times(source, "r2", 3);  // failed once here: takes the later failure
  fail_times(target, "r2", 1);
  fail_times(source, "r3", 1);  // failed 3 times here: keeps its own
  fail_times(target, "r3", 3);

  target.merge_from(source_file.path());
  for (const char* id : {"r1", "r2", "r3"}) {
    const RunInfo r = *target.run(id);
    EXPECT_EQ(r.state, kFailed) << id;
    EXPECT_EQ(r.attempts, 3) << id;
    EXPECT_EQ(r.error, "diverged 3") << id;
  }
  const auto once = everything(target);
  target.merge_from(source_file.path());  // and again: nothing changes
  EXPECT_EQ(everything(target), once);
}

TEST_F(MergeTest, AddsLinksAndAxesToACampaignBothHaveButKeepsThisFilesSpec) {
  target.register_campaign("c", R"({"name":"c","here":true})", {}, {{"r1", new_run("r1", 0.1).params_json, {}}});
  source.register_campaign("c", R"({"name":"c","there":true})", kAxes, {new_run("r1", 0.1), new_run("r2", 0.2)});
  source.register_campaign("other", "{}", {}, {new_run("r2", 0.2)});

  const auto report = target.merge_from(source_file.path());
  EXPECT_EQ(report.runs_added, 1);  // r2
  EXPECT_EQ(report.results_copied, 0);
  EXPECT_EQ(target.campaigns(), (std::vector<std::string>{"c", "other"}));
  EXPECT_EQ(target.campaign_spec("c"), R"({"name":"c","here":true})");
  EXPECT_EQ(target.campaign_axes("c"), kAxes);  // this file had none at that position
  EXPECT_EQ(target.runs("c").size(), 2u);
  EXPECT_EQ(target.runs("other").size(), 1u);
  // A link this file already has is kept as it is (here r1 was registered without grid values).
  EXPECT_EQ(rows(target, "SELECT grid_json FROM campaign_runs WHERE campaign = 'c' AND run_id = 'r1'"),
            (Rows{{Value(std::string("{}"))}}));
  EXPECT_EQ(rows(target, "SELECT grid_json FROM campaign_runs WHERE campaign = 'c' AND run_id = 'r2'"),
            rows(source, "SELECT grid_json FROM campaign_runs WHERE campaign = 'c' AND run_id = 'r2'"));
}

TEST_F(MergeTest, CopiesTheResultsOfRunsDoneThereButNotHere) {
  for (Store* file : {&source, &target})
    file->register_campaign("c", "{}", kAxes, {new_run("r1", 0.1), new_run("r2", 0.2), new_run("r3", 0.3)});
  ASSERT_TRUE(target.claim("r1"));  // running here, with a checkpoint ...
  target.save_checkpoint("r1", 50, {9, 9});
  ASSERT_TRUE(target.claim("r2"));  // ... and failed here
  target.fail("r2", "diverged");
  finish(source, "r1", 2.0);
  finish(source, "r2", 3.0);

  const auto report = target.merge_from(source_file.path());
  EXPECT_EQ(report.runs_added, 0);
  EXPECT_EQ(report.results_copied, 2);
  for (const char* id : {"r1", "r2"}) EXPECT_EQ(results_of(target, id), results_of(source, id)) << id;
  EXPECT_EQ(target.run("r2")->error, "");  // the failure here is over
  EXPECT_FALSE(target.latest_checkpoint("r1").has_value());  // done: no restart point left
  EXPECT_EQ(target.run("r3")->state, kPending);
  EXPECT_DOUBLE_EQ(target.scalars("r2").at("mass_flux_mean"), 3.0);
  EXPECT_EQ(target.series("r1").at(1).values, (std::vector<double>{2.0, 4.0, 6.0}));
  EXPECT_EQ(target.maps("r2").at(0).data, (std::vector<float>{3.0f, 1.0f}));
}

TEST_F(MergeTest, NeverTouchesARunDoneHere) {
  for (Store* file : {&source, &target}) file->register_campaign("c", "{}", kAxes, {new_run("r1", 0.1)});
  finish(target, "r1", 1.0);
  finish(source, "r1", 7.0);  // done there too, with other results
  target.put_scalars("r1", {{"vfd", 0.5}});  // and derived results only here
  const auto before = results_of(target, "r1");
  ASSERT_NE(before, results_of(source, "r1"));

  const auto report = target.merge_from(source_file.path());
  EXPECT_EQ(report.results_copied, 0);
  EXPECT_EQ(report.runs_added, 0);
  EXPECT_EQ(results_of(target, "r1"), before);
  EXPECT_DOUBLE_EQ(target.scalars("r1").at("vfd"), 0.5);
}

TEST_F(MergeTest, IsIdempotent) {
  source.register_campaign("c", "{}", kAxes, {new_run("r1", 0.1), new_run("r2", 0.2)});
  target.register_campaign("c", "{}", kAxes, {new_run("r2", 0.2), new_run("r3", 0.3)});
  finish(source, "r1", 1.0);
  finish(source, "r2", 2.0);
  finish(target, "r3", 3.0);
  TempDb other_file("other");  // a second shard
  {
    Store other = Store::open(other_file.path(), {.create = true});
    other.register_campaign("d", "{}", {}, {new_run("r4", 0.4)});
    finish(other, "r4", 4.0);
  }

  const auto first = target.merge_from(source_file.path());
  EXPECT_EQ(first.runs_added, 1);
  EXPECT_EQ(first.results_copied, 2);
  target.merge_from(other_file.path());
  const auto merged = everything(target);

  for (const std::string& path : {source_file.path(), other_file.path(), source_file.path()}) {
    const auto again = target.merge_from(path);
    EXPECT_EQ(again.runs_added, 0) << path;
    EXPECT_EQ(again.results_copied, 0) << path;
    EXPECT_EQ(everything(target), merged) << path;
  }
  EXPECT_EQ(target.counts().size(), 2u);
  EXPECT_EQ(count(target, "SELECT count(*) FROM runs WHERE state = 'done'"), 4);
}

TEST_F(MergeTest, RefusesASourceThatIsNotAResultsFile) {
  target.register_campaign("c", "{}", kAxes, {new_run("r1", 0.1)});
  finish(target, "r1", 1.0);
  const auto before = everything(target);

  TempDb missing("missing"), text("text"), foreign("foreign"), empty("empty"), newer("newer");
  std::ofstream(text.path()) << "this is not a database, just a text file that is long enough to "
                                "look like a header page to nobody";
  Database(foreign.path()).exec("CREATE TABLE something_else (x)");
  { Database created(empty.path()); }  // an SQLite file with nothing in it
  {
    Store::open(newer.path(), {.create = true});
    Database(newer.path(), SQLITE_OPEN_READWRITE).exec("PRAGMA user_version = 99");
  }
  const std::vector<std::pair<std::string, std::string>> cases = {
      {missing.path(), "no such results file"},
      {text.path(), "not a database"},
      {foreign.path(), "not a pipeflow results file"},
      {empty.path(), "not a pipeflow results file"},
      {newer.path(), "schema version 99"}};
  for (const auto& [path, reason] : cases) {
    std::string message;
    try {
      target.merge_from(path);
    } catch (const StoreError& e) {
      message = e.what();
    }
    EXPECT_NE(message.find(path), std::string::npos) << message;
    EXPECT_NE(message.find(reason), std::string::npos) << reason << " -> " << message;
    EXPECT_EQ(everything(target), before) << path;  // nothing written
    EXPECT_EQ(attached(target), (std::vector<std::string>{"main", "temp"})) << path;  // src detached
  }
  EXPECT_FALSE(std::filesystem::exists(missing.path()));  // and not created either

  source.register_campaign("c", "{}", kAxes, {new_run("r2", 0.2)});  // a real shard still merges
  EXPECT_EQ(target.merge_from(source_file.path()).runs_added, 1);
}

}  // namespace
}  // namespace pipeflow::db
