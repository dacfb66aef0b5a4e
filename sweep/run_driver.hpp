// One way to drive a campaign's run (docs/architecture.md): from its latest checkpoint to its end,
// checkpointing on a wall-clock cadence, reporting progress and stopping on request. The local
// scheduler and the MPI worker both call drive_run, each with its own sink (the single writer of
// the results file, or the MPI mailbox to rank 0). The queue preparation, the engine count and the
// progress interval are here once too.
#pragma once
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "db/store.hpp"
#include "engine/scene.hpp"
#include "sweep/run_ledger.hpp"
#include "sweep/scheduler.hpp"

namespace pipeflow {

/// Wall seconds between a running run's progress updates (the `progress` column of `status`).
inline constexpr double kProgressEverySeconds = 2.0;

/// Where a driven run's intermediate state goes.
class RunSink {
 public:
  virtual ~RunSink() = default;
  /// A checkpoint on the cadence (SchedulerOptions::checkpoint_every).
  virtual void checkpoint(std::int64_t step, std::vector<std::uint8_t> blob) = 0;
  /// The fraction of the run's steps done, every kProgressEverySeconds.
  virtual void progress(double fraction) = 0;
  /// Grain-steps done since the last call (for a progress line's rate and ETA).
  virtual void advanced(double /*particle_steps*/) {}
  /// Threads the run may step on until the next sample (threads_per_run; asked before each).
  virtual int threads() { return 1; }
};

/// The scheduler's hand-out rule (docs/performance.md, "Issue 16: threads inside a run"): while some run
/// waits for a thread, one thread per run, as before; once none waits, the pool's `threads` are
/// shared among the `running` runs, ceil(threads / running) each (a run below
/// kParallelMinGrains grains steps serially anyway). The result changes no bit of any run.
int threads_per_run(int threads, long running, bool runs_waiting);

/// How a driven run ended: finished (with its results) or interrupted (with its last state).
struct RunEnd {
  bool finished = false;
  db::RunResults results;          ///< finished
  std::int64_t step = 0;           ///< interrupted: the step of `checkpoint`
  std::vector<std::uint8_t> checkpoint;
};

/// Runs `scene` from `checkpoint` (empty: from the start; an unusable one is reported on stderr
/// with `log_prefix` and the run restarts) until it ends or `halted()` says stop, on
/// sink.threads() threads of the calling TBB arena, asked again before every sample. Exceptions
/// of the run (a diverged engine, ...) and of the sink propagate to the caller.
RunEnd drive_run(const std::string& run_id, const Scene& scene, const std::vector<std::uint8_t>& checkpoint,
                 const SchedulerOptions& opt, const std::function<bool()>& halted, RunSink& sink,
                 const std::string& log_prefix = "pipeflow");

/// A run to do, with its parsed scene.
struct QueuedRun {
  db::RunInfo info;
  Scene scene;
};

/// The runs to do in this process: stale `running` runs (their process died: its death is counted,
/// and a run at opt.death_limit deaths in a row is failed for good, sweep/process_deaths.hpp) and
/// failed runs with attempts left go back to pending first (the caller holds the run lock), then
/// every pending run of `campaign` ("" for all), at most opt.max_runs of them. A pending run whose
/// stored parameters no longer parse as a scene (written by another version, edited by hand) is
/// marked failed with the parse error stored, once, and left out (RunLedger::reject); the ledger
/// counts those and the runs failed for their deaths.
std::vector<QueuedRun> prepare_queue(RunLedger& ledger, const std::string& campaign, const SchedulerOptions& opt);

/// Engines at once: opt.threads, or every core when 0.
int engine_threads(const SchedulerOptions& opt);

}  // namespace pipeflow
