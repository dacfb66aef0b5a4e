// Poison runs (docs/faults.md "Poison runs"): a run whose process dies while it is running (a crash
// of its own, an OOM kill, a hard kill from the batch system) is counted, and at
// SchedulerOptions::death_limit deaths in a row it is marked failed instead of being retried by
// every resume, taking the other runs of its process down with it each time.
//
// The record lives in the run lock file (DB.lock, sweep/scheduler.hpp RunLock), which the holder
// of the results file owns: its pid, the crash record a fatal signal handler leaves there (the
// signal and the run whose engine thread received it) and one line per run with its deaths so far.
// The results file keeps only what it always kept (a run's state, attempts and error), so every
// write to it stays one transaction.
#pragma once
#include <cstdint>
#include <map>
#include <string>

#include "db/store.hpp"
#include "sweep/run_ledger.hpp"
#include "sweep/scheduler.hpp"

namespace pipeflow {

/// A run's process deaths in a row, and what it had reached at the last one.
struct DeathCount {
  int deaths = 0;
  std::int64_t step = -1;  ///< its newest checkpoint's step at the last death (-1: none)
  int signal = 0;          ///< the last death's signal, 0 when nothing recorded it
};

/// What a run lock file says: its holder, the crash its previous holder recorded, the counts.
struct LockRecord {
  std::string pid;
  int crash_signal = 0;   ///< 0: the previous holder recorded no crash (it ended, or SIGKILL)
  std::string crash_run;  ///< the run whose thread received crash_signal ("" if none was running)
  std::map<std::string, DeathCount> deaths;
};
/// Reads a lock file's text; lines it does not understand are ignored (a count lost to a torn
/// write means more retries, never fewer).
LockRecord parse_lock_record(const std::string& text);
/// The text of a lock file: the pid line and one `deaths` line per run (no crash record).
std::string format_lock_record(const LockRecord& record);

/// RunLock hands its file to the crash handler and the death ledger of this process (one lock is
/// held at a time: run, resume and shard lock one results file); nullptr / -1 when released.
void hold_lock_record(int fd, LockRecord previous);
void release_lock_record();

/// The runs a dead process left `running` in `campaign` ("" for all): each gets its death counted
/// (docs/faults.md: a recorded crash counts against the run that crashed only; a death nothing
/// recorded counts against every run in flight that saved no checkpoint since its previous death,
/// and restarts the count of the others at 1), those at opt.death_limit are failed for good
/// (RunLedger::give_up), the rest go back to pending with their attempt given back. Without a held
/// lock record (a bare Store in a test) it only requeues. Returns the runs failed.
long count_deaths_and_requeue(RunLedger& ledger, const std::string& campaign, const SchedulerOptions& opt);

/// The failure text of a run that reached the limit: "the process died K times while this run
/// was running (last: signal ...)".
std::string death_message(const DeathCount& count);

/// While it lives, the calling thread is driving `run_id`: a fatal signal it receives (SIGSEGV,
/// SIGABRT, SIGBUS, SIGFPE, SIGILL) is recorded against that run, in the held lock file, and named
/// on stderr; then the signal takes its course (the previous handler, or the default: the process
/// dies). Installs the handlers on first use.
class CurrentRun {
 public:
  explicit CurrentRun(const std::string& run_id);
  ~CurrentRun();
  CurrentRun(const CurrentRun&) = delete;
  CurrentRun& operator=(const CurrentRun&) = delete;
};

/// The tests' fault hook: with PIPEFLOW_FAULT_CRASH_RUN=RUN_ID[:SEGV|ABRT|KILL] in the
/// environment, the process kills itself with that signal (default SEGV) when run RUN_ID has
/// advanced its first sample. Unset (as outside the tests), it does nothing.
void crash_if_asked(const std::string& run_id);

}  // namespace pipeflow
