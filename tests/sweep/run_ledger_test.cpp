// The run ledger (sweep/run_ledger.hpp) on a real results file: each step of a run's life writes
// the state it names, with its checkpoint or results, and counts what it ended as; a step whose
// write fails counts the run unsaved and leaves the file as it was; the failed file is reported
// once; the run budget for a next round; and the step between rounds (sweep/campaign_rounds.hpp)
// registers nothing once the session was interrupted.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "db/store.hpp"
#include "sweep/campaign_rounds.hpp"
#include "sweep/run_ledger.hpp"
#include "sweep/spec.hpp"

namespace pipeflow {
namespace {

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

class LedgerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = std::filesystem::temp_directory_path() / ("pf_ledger_" + std::string(info->name()) + "_" +
                                                      std::to_string(::getpid()));
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    path_ = (dir_ / "l.sqlite").string();
    store_.emplace(db::Store::open(path_, {.create = true}));
    store_->register_campaign("c", "{}", {}, {{"a", "{}", {}}, {"b", "{}", {}}, {"c", "{}", {}}});
    ledger_.emplace(*store_, path_);
  }
  void TearDown() override {
    ledger_.reset();
    store_.reset();
    std::filesystem::remove_all(dir_);
  }
  db::RunInfo run(const std::string& id) { return *store_->run(id); }
  static db::RunResults results() {
    db::RunResults r;
    r.scalars = {{"mass_flux_mean", 1.5}};
    r.series = {{"time", {0, 1, 2}}};
    r.maps = {{"density_s0", 1, 2, 0, 1, 0, 1, {0.5f, 0.25f}}};
    r.stop_reason = "duration";
    return r;
  }

  std::filesystem::path dir_;
  std::string path_;
  std::optional<db::Store> store_;
  std::optional<RunLedger> ledger_;
};

TEST_F(LedgerTest, ClaimCheckpointSaveWritesTheRunDoneWithItsResults) {
  const auto claimed = ledger_->claim("a");
  ASSERT_TRUE(claimed);
  EXPECT_FALSE(claimed->checkpoint);  // a fresh run starts from the beginning
  EXPECT_EQ(run("a").state, db::kRunning);
  ledger_->checkpoint("a", 10, {1, 2});
  ledger_->progress("a", 0.5);
  EXPECT_EQ(store_->latest_checkpoint("a")->step, 10);
  EXPECT_DOUBLE_EQ(run("a").progress, 0.5);
  ledger_->save("a", results());
  EXPECT_EQ(run("a").state, db::kDone);
  EXPECT_EQ(store_->scalars("a").at("mass_flux_mean"), 1.5);
  EXPECT_EQ(store_->series("a").size(), 1u);
  EXPECT_FALSE(store_->latest_checkpoint("a"));  // a done run keeps no checkpoint
  const SchedulerReport r = ledger_->report();
  EXPECT_EQ(r.done, 1);
  EXPECT_EQ(r.failed + r.interrupted + r.skipped + r.unsaved, 0);
}

TEST_F(LedgerTest, AnInterruptedRunGoesOnFromItsCheckpointWithoutUsingAnAttempt) {
  ASSERT_TRUE(ledger_->claim("a"));
  ledger_->interrupt("a", 42, {7, 7});
  EXPECT_EQ(run("a").state, db::kPending);
  EXPECT_EQ(run("a").attempts, 0);
  EXPECT_EQ(ledger_->report().interrupted, 1);
  const auto again = ledger_->claim("a");
  ASSERT_TRUE(again && again->checkpoint);
  EXPECT_EQ(again->checkpoint->step, 42);
  EXPECT_EQ(again->checkpoint->blob, (std::vector<std::uint8_t>{7, 7}));
  ledger_->release("a");  // handed out but never run: back untouched, not counted
  EXPECT_EQ(run("a").state, db::kPending);
  EXPECT_EQ(run("a").attempts, 0);
  EXPECT_EQ(ledger_->report().interrupted, 1);
}

TEST_F(LedgerTest, ARunTakenElsewhereIsSkipped) {
  db::Store other = db::Store::open(path_);
  ASSERT_TRUE(other.claim("a"));
  EXPECT_FALSE(ledger_->claim("a"));
  EXPECT_EQ(ledger_->report().skipped, 1);
  EXPECT_EQ(run("a").attempts, 1);  // the other process's attempt only
}

TEST_F(LedgerTest, FailuresAreRecordedWithTheirText) {
  ASSERT_TRUE(ledger_->claim("a"));
  ::testing::internal::CaptureStderr();
  ledger_->record_failure("a", "diverged at t = 0.1 s", "rank 2");
  ledger_->reject("b", "run b: not a scene");
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_TRUE(contains(err, "pipeflow: run a failed (rank 2): diverged at t = 0.1 s")) << err;
  EXPECT_TRUE(contains(err, "pipeflow: run b failed: run b: not a scene")) << err;
  EXPECT_EQ(run("a").state, db::kFailed);
  EXPECT_EQ(run("a").error, "diverged at t = 0.1 s");
  EXPECT_EQ(run("a").attempts, 1);
  EXPECT_EQ(run("b").state, db::kFailed);
  EXPECT_EQ(run("b").error, "run b: not a scene");
  ASSERT_TRUE(ledger_->claim("c"));
  ::testing::internal::CaptureStderr();
  ledger_->give_up("c", "the process died 3 times", 3);
  ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(run("c").state, db::kFailed);
  EXPECT_EQ(run("c").attempts, 3);  // final: no retry takes it
  EXPECT_EQ(ledger_->report().failed, 3);
}

TEST_F(LedgerTest, AWriteThatFailsCountsTheRunUnsavedAndWritesNothing) {
  // `a` is pending, not running: save refuses it, as it would a run whose state could not be
  // written before.
  EXPECT_THROW(ledger_->save("a", results()), db::StoreError);
  EXPECT_EQ(run("a").state, db::kPending);
  EXPECT_TRUE(store_->scalars("a").empty());
  const SchedulerReport r = ledger_->report();
  EXPECT_EQ(r.unsaved, 1);
  EXPECT_EQ(r.done, 0);
  EXPECT_THROW(ledger_->claim("nope"), db::StoreError);
  EXPECT_EQ(ledger_->report().unsaved, 2);
}

TEST_F(LedgerTest, AFailedResultsFileIsReportedOnceAndBreaksTheLedger) {
  EXPECT_FALSE(ledger_->broken());
  ::testing::internal::CaptureStderr();
  ledger_->store_failed("a", "checkpoint", db::StoreError("disk is full"));
  ledger_->store_failed("b", "writing its state", db::StoreError("disk is full"));
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_TRUE(ledger_->broken());
  EXPECT_TRUE(contains(err, "pipeflow: error: run a: checkpoint: results database error: disk is full")) << err;
  EXPECT_TRUE(contains(err, "then: pipeflow resume --db " + path_)) << err;
  EXPECT_FALSE(contains(err, "run b")) << err;  // once
  EXPECT_EQ(ledger_->report().unsaved, 0);       // no run is at fault
}

TEST_F(LedgerTest, TheBudgetLeavesWhatTheSessionHasNotUsed) {
  SchedulerOptions session;
  EXPECT_EQ(ledger_->budget_for_next_round(session)->max_runs, -1);  // no limit stays none
  session.max_runs = 3;
  EXPECT_EQ(ledger_->budget_for_next_round(session)->max_runs, 3);
  ASSERT_TRUE(ledger_->claim("a"));
  ledger_->save("a", results());
  ASSERT_TRUE(ledger_->claim("b"));
  ::testing::internal::CaptureStderr();
  ledger_->record_failure("b", "diverged");
  ::testing::internal::GetCapturedStderr();
  ASSERT_TRUE(ledger_->claim("c"));
  ledger_->interrupt("c", 1, {1});  // not ended: it does not use the budget
  EXPECT_EQ(ledger_->budget_for_next_round(session)->max_runs, 1);
  session.max_runs = 2;
  EXPECT_FALSE(ledger_->budget_for_next_round(session));
}

/// A replicates campaign of one point registered in `store`: seeds 1 and 2 at once, a third
/// when their values are far apart.
Campaign register_replicates(db::Store& store) {
  const Campaign c = campaign_from_json(Json::parse(R"({"name": "rep",
    "base": {"pipe": {"length": 0.05}, "time": {"duration": 0.1}}, "grid": {"volume_fraction": [0.2]},
    "replicates": {"result": "mass_flux_mean", "stderr_rel": 0.001, "min": 2, "max": 3}})"));
  EXPECT_EQ(register_decided_runs(store, c), 2u);
  return c;
}

/// Every pending run of `campaign` claimed and saved with mass_flux_mean 1, 2, ... in turn.
void finish_pending(RunLedger& ledger, const std::string& campaign) {
  double value = 1;
  for (const db::RunInfo& r : ledger.store().runs(campaign, db::kPending)) {
    ASSERT_TRUE(ledger.claim(r.run_id));
    db::RunResults res;
    res.scalars = {{"mass_flux_mean", value++}};
    ledger.save(r.run_id, res);
  }
}

TEST_F(LedgerTest, TheNextRoundIsRegisteredOnceEverythingBeforeItIsFinal) {
  register_replicates(*store_);
  EXPECT_FALSE(begin_next_round(*ledger_, "rep", SchedulerOptions{}));  // seeds 1 and 2 still pending
  finish_pending(*ledger_, "rep");
  SchedulerOptions session;
  session.max_runs = 5;
  const auto next = begin_next_round(*ledger_, "rep", session);
  ASSERT_TRUE(next);
  EXPECT_EQ(next->max_runs, 3);  // 5 less the 2 done
  EXPECT_EQ(store_->runs("rep").size(), 3u);
  EXPECT_EQ(store_->runs("rep", db::kPending).size(), 1u);
  finish_pending(*ledger_, "rep");
  EXPECT_FALSE(begin_next_round(*ledger_, "rep", session));  // max seeds: nothing more
  EXPECT_FALSE(begin_next_round(*ledger_, "c", session));    // no refine or replicates block
}

TEST_F(LedgerTest, NoNextRoundIsDecidedAfterAnInterruption) {
  register_replicates(*store_);
  finish_pending(*ledger_, "rep");
  ASSERT_TRUE(ledger_->claim("a"));  // a run of the other campaign, cut short in this session
  ledger_->interrupt("a", 1, {1});
  EXPECT_FALSE(begin_next_round(*ledger_, "rep", SchedulerOptions{}));
  EXPECT_EQ(store_->runs("rep").size(), 2u);  // the next session decides it from the same results
  RunLedger next_session(*store_, path_);
  EXPECT_TRUE(begin_next_round(next_session, "rep", SchedulerOptions{}));
  EXPECT_EQ(store_->runs("rep").size(), 3u);
}

}  // namespace
}  // namespace pipeflow
