#include "sweep/run_driver.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <thread>

#include "engine/json_reader.hpp"
#include "sweep/process_deaths.hpp"
#include "sweep/run_results.hpp"
#include "sweep/scene_run.hpp"
#include "sweep/snapshot_series.hpp"

namespace pipeflow {

namespace {
using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }
}  // namespace

RunEnd drive_run(const std::string& run_id, const Scene& scene, const std::vector<std::uint8_t>& checkpoint,
                 const SchedulerOptions& opt, const std::function<bool()>& halted, RunSink& sink,
                 const std::string& log_prefix) {
  std::unique_ptr<SceneRunner> runner;
  if (!checkpoint.empty()) {
    try {
      runner = std::make_unique<SceneRunner>(scene, checkpoint);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "\n%s: warning: run %s: checkpoint unusable (%s); restarting it\n", log_prefix.c_str(),
                   run_id.c_str(), e.what());
    }
  }
  if (!runner) runner = std::make_unique<SceneRunner>(scene);
  const double grains = static_cast<double>(runner->particles());
  auto last_checkpoint = Clock::now(), last_progress = Clock::now();
  std::int64_t counted = runner->engine().step_count();
  const CurrentRun current(run_id);  // a fatal signal on this thread is this run's
  RunEnd end;
  // Snapshots (output.vtk_every) stop the stepping at their steps, between steps: the engine's
  // bits are those of a run without them.
  std::unique_ptr<SnapshotSeries> snapshots;
  if (scene.output.vtk_every > 0 && !opt.snapshot_db.empty()) {
    snapshots = std::make_unique<SnapshotSeries>(snapshot_dir(opt.snapshot_db, run_id), scene.output.vtk_every);
    snapshots->resume_at(runner->engine().time());
    snapshots->maybe_write(runner->engine());
  }
  while (true) {
    runner->set_threads(sink.threads());
    const bool more = runner->advance(snapshots ? snapshots->steps_to_next(runner->engine().step_count()) : INT64_MAX);
    crash_if_asked(run_id);
    if (snapshots) snapshots->maybe_write(runner->engine());
    if (!more) break;
    const std::int64_t step = runner->engine().step_count();
    sink.advanced(grains * static_cast<double>(step - counted));
    counted = step;
    if (halted()) {
      end.step = step;
      end.checkpoint = runner->checkpoint();
      return end;
    }
    if (since(last_checkpoint) >= opt.checkpoint_every) {
      sink.checkpoint(step, runner->checkpoint());
      last_checkpoint = Clock::now();
    }
    if (since(last_progress) >= kProgressEverySeconds) {
      sink.progress(runner->progress());
      last_progress = Clock::now();
    }
  }
  const std::int64_t step = runner->engine().step_count();
  sink.advanced(grains * static_cast<double>(step - counted));
  end.finished = true;
  end.results = results_of(*runner, scene);
  return end;
}

int threads_per_run(int threads, long running, bool runs_waiting) {
  if (runs_waiting || running <= 0 || threads <= 1) return 1;
  return static_cast<int>((threads + running - 1) / running);
}

std::vector<QueuedRun> prepare_queue(RunLedger& ledger, const std::string& campaign, const SchedulerOptions& opt) {
  // The caller holds the lock: anything "running" is stale, left by a process that died.
  count_deaths_and_requeue(ledger, campaign, opt);
  ledger.store().requeue_failed(opt.max_attempts, campaign);
  std::vector<QueuedRun> queue;
  for (db::RunInfo& info : ledger.store().runs(campaign, db::kPending)) {
    if (opt.max_runs >= 0 && static_cast<long>(queue.size()) >= opt.max_runs) break;
    try {
      Scene scene = scene_from_json(parse_json_text(info.params_json, "run " + info.run_id));
      queue.push_back({std::move(info), std::move(scene)});
    } catch (const std::exception& e) {
      ledger.reject(info.run_id, e.what());
    }
  }
  return queue;
}

int engine_threads(const SchedulerOptions& opt) {
  return opt.threads > 0 ? opt.threads : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

}  // namespace pipeflow
