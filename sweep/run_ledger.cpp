#include "sweep/run_ledger.hpp"

#include <cstdio>
#include <utility>

namespace pipeflow {

void report_run_failure(const std::string& run_id, const std::string& what, const std::string& where) {
  std::fprintf(stderr, "\npipeflow: run %s failed%s: %s\n", run_id.c_str(), where.empty() ? "" : (" (" + where + ")").c_str(),
               what.c_str());
}

RunLedger::RunLedger(db::Store& store, std::string db_path) : store_(store), db_path_(std::move(db_path)) {}

template <class Write>
void RunLedger::ending(long SchedulerReport::*outcome, Write&& write) {
  try {
    write();
  } catch (const db::StoreError&) {
    count(&SchedulerReport::unsaved);
    throw;
  }
  count(outcome);
}

std::optional<ClaimedRun> RunLedger::claim(const std::string& run_id) {
  try {
    if (!store_.claim(run_id)) {
      count(&SchedulerReport::skipped);
      return std::nullopt;
    }
    std::string warning;
    ClaimedRun claimed{store_.latest_checkpoint(run_id, &warning)};
    if (!warning.empty()) std::fprintf(stderr, "\npipeflow: warning: run %s: %s\n", run_id.c_str(), warning.c_str());
    return claimed;
  } catch (const db::StoreError&) {
    count(&SchedulerReport::unsaved);
    throw;
  }
}

void RunLedger::checkpoint(const std::string& run_id, std::int64_t step, const std::vector<std::uint8_t>& blob) {
  store_.save_checkpoint(run_id, step, blob);
}

void RunLedger::progress(const std::string& run_id, double fraction) {
  try {
    store_.set_progress(run_id, fraction);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "\npipeflow: warning: run %s: progress failed: %s\n", run_id.c_str(), e.what());
  }
}

void RunLedger::save(const std::string& run_id, const db::RunResults& results) {
  ending(&SchedulerReport::done, [&] { store_.finish(run_id, results); });
}

void RunLedger::interrupt(const std::string& run_id, std::int64_t step, const std::vector<std::uint8_t>& blob) {
  ending(&SchedulerReport::interrupted, [&] { store_.interrupt(run_id, step, blob); });
}

void RunLedger::release(const std::string& run_id) { store_.release(run_id); }

void RunLedger::record_failure(const std::string& run_id, const std::string& what, const std::string& where) {
  report_run_failure(run_id, what, where);
  ending(&SchedulerReport::failed, [&] { store_.fail(run_id, what); });
}

void RunLedger::reject(const std::string& run_id, const std::string& what) {
  // Its parameters will not parse on a retry either: failed now, with the reason stored.
  report_run_failure(run_id, what);
  ending(&SchedulerReport::failed, [&] {
    if (store_.claim(run_id)) store_.fail(run_id, what);
  });
}

void RunLedger::give_up(const std::string& run_id, const std::string& why, int max_attempts) {
  ending(&SchedulerReport::failed, [&] { store_.give_up(run_id, why, max_attempts); });
  report_run_failure(run_id, why);
}

void RunLedger::store_failed(const std::string& run_id, const char* what, const std::exception& e) {
  // A results database that cannot be written (disk full, read-only, I/O error, another writer
  // holding it past the busy timeout) stops the whole campaign, like Ctrl-C: the other runs' work
  // could not be saved either (tests/faults/faults.py disk-full: the scheduler used to compute every
  // remaining run to the end and mark runs failed, using up their attempts). A run whose state
  // cannot be written stays `running` in the file, and the next `resume` continues it from its
  // last checkpoint. Reported once.
  if (broken_.exchange(true)) return;
  std::fprintf(stderr,
               "\npipeflow: error: run %s: %s: results database error: %s\n"
               "pipeflow: stopping all runs; free space or fix the file, then: pipeflow resume --db %s\n",
               run_id.c_str(), what, e.what(), db_path_.c_str());
}

SchedulerReport RunLedger::report() const {
  std::lock_guard<std::mutex> g(tally_m_);
  return tally_;
}

void RunLedger::count(long SchedulerReport::*field, long n) {
  std::lock_guard<std::mutex> g(tally_m_);
  tally_.*field += n;
}

std::optional<SchedulerOptions> RunLedger::budget_for_next_round(const SchedulerOptions& session) const {
  SchedulerOptions next = session;
  if (session.max_runs < 0) return next;
  const SchedulerReport so_far = report();
  next.max_runs = session.max_runs - (so_far.done + so_far.failed);
  if (next.max_runs <= 0) return std::nullopt;
  return next;
}

}  // namespace pipeflow
