// The poison-run rule (sweep/process_deaths.hpp, docs/faults.md "Poison runs") on a real results
// file and run lock, with the deaths staged by hand: a process "dies" by dropping its Store and
// RunLock with runs left running, a crash by appending the handler's line to the lock file.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include "db/store.hpp"
#include "sweep/process_deaths.hpp"
#include "sweep/scheduler.hpp"

namespace pipeflow {
namespace {

class DeathsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() / ("pf_deaths_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
    db_ = (dir_ / "d.sqlite").string();
    db::Store s = db::Store::open(db_, {.create = true});
    s.register_campaign("c", "{}", {}, {{"a", "{}", {}}, {"b", "{}", {}}});
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  /// One process: takes the lock, counts the deaths of the one before, claims `claim`, saves a
  /// checkpoint of `a` at `step` if >= 0, appends `crash` to the lock file, and dies (returns).
  long session(const std::vector<std::string>& claim, std::int64_t step = -1, const std::string& crash = "") {
    RunLock lock(db_);
    db::Store s = db::Store::open(db_);
    RunLedger ledger(s, db_);
    const long failed = count_deaths_and_requeue(ledger, "", SchedulerOptions{});
    for (const auto& id : claim) s.claim(id);
    if (step >= 0) s.save_checkpoint("a", step, {1, 2, 3});
    if (!crash.empty()) std::ofstream(db_ + ".lock", std::ios::app) << crash << "\n";
    return failed;
  }
  std::string state(const std::string& id) { return db::Store::open(db_).run(id)->state; }

  std::filesystem::path dir_;
  std::string db_;
};

TEST_F(DeathsTest, ARecordedCrashBlamesOnlyItsRunAndTheThirdFailsIt) {
  for (int k = 0; k < 3; ++k) EXPECT_EQ(session({"a", "b"}, -1, "crash 11 a"), 0);
  EXPECT_EQ(session({}), 1);  // the third death counted
  const auto a = *db::Store::open(db_).run("a");
  EXPECT_EQ(a.state, db::kFailed);
  EXPECT_EQ(a.attempts, 3);
  EXPECT_EQ(a.error, "the process died 3 times while this run was running (last: signal 11, SIGSEGV)");
  EXPECT_EQ(state("b"), db::kPending);  // a bystander each time
  EXPECT_EQ(db::Store::open(db_).run("b")->attempts, 0);
  EXPECT_EQ(db::Store::open(db_).requeue_failed(3), 0);  // final
  EXPECT_EQ(db::Store::open(db_).retry_failed(), 1);
  EXPECT_EQ(state("a"), db::kPending);
}

TEST_F(DeathsTest, AnUnrecordedDeathBlamesTheRunsThatMadeNoProgress) {
  session({"a", "b"}, 10);  // a checkpointed, b did not
  session({"a", "b"}, 20);  // a moved on (count 1 again), b: 2
  EXPECT_EQ(session({"a", "b"}, 30), 0);  // b: 3 at the next start
  EXPECT_EQ(session({}), 1);
  EXPECT_EQ(state("a"), db::kPending);
  const auto b = *db::Store::open(db_).run("b");
  EXPECT_EQ(b.state, db::kFailed);
  EXPECT_EQ(b.error,
            "the process died 3 times while this run was running (last: signal not recorded: SIGKILL, or a death "
            "outside this process's handlers)");
}

TEST_F(DeathsTest, TheLockFileKeepsPidAndCountsAndDropsFinishedRuns) {
  session({"a"});
  session({});  // a: 1 death, then pending
  std::ifstream in(db_ + ".lock");
  std::stringstream text;
  text << in.rdbuf();
  const LockRecord r = parse_lock_record(text.str());
  ASSERT_EQ(r.deaths.count("a"), 1u);
  EXPECT_EQ(r.deaths.at("a").deaths, 1);
  EXPECT_EQ(parse_lock_record(format_lock_record(r)).deaths.at("a").step, -1);
  EXPECT_EQ(parse_lock_record("123\ngarbage\ndeaths x\ncrash 6 -\n").crash_signal, 6);
  EXPECT_TRUE(parse_lock_record("123\ncrash 6 -\n").crash_run.empty());
}

}  // namespace
}  // namespace pipeflow
