#include "sweep/scheduler.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>
#include <tbb/global_control.h>
#include <tbb/task_arena.h>
#include <tbb/task_group.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <condition_variable>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <deque>
#include <filesystem>
#include <functional>
#include <future>
#include <mutex>
#include <thread>

#include "sweep/run_analysis.hpp"
#include "sweep/scene_run.hpp"

namespace pipeflow {

// ------------------------------------------------------------------------------ stop signals
namespace {
std::atomic<int> g_signals{0};
extern "C" void on_signal(int) {
  if (g_signals.fetch_add(1) >= 1) std::_Exit(130);  // second Ctrl-C: stop at once
  const char msg[] = "\npipeflow: stopping - running engines checkpoint and stop (Ctrl-C again to quit now)\n";
  [[maybe_unused]] auto n = write(2, msg, sizeof msg - 1);
}
}  // namespace

void install_stop_handlers() {
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
}
bool stop_requested() { return g_signals.load() > 0; }

// ------------------------------------------------------------------------------ run lock
RunLock::RunLock(const std::string& db_path) {
  // The lock file sits next to the database's real path, so that every spelling of the path
  // (relative, with "..", through a symbolic link to the file or to a folder) meets the same lock
  // (tests/faults/faults.py two-runners: a symlinked path used to get a second runner in).
  std::error_code ec;
  const std::filesystem::path real = std::filesystem::weakly_canonical(db_path, ec);
  const std::string path = (ec ? db_path : real.string()) + ".lock";
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT, 0644);
  if (fd_ < 0) {
    const int err = errno;
    throw std::runtime_error("cannot create lock file " + path + ": " + std::strerror(err) +
                             (err == EROFS || err == EACCES
                                  ? " (run and resume write next to the results file; status, query and "
                                    "export only read it)"
                                  : ""));
  }
  if (flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    char buf[32] = {0};
    [[maybe_unused]] auto n = pread(fd_, buf, sizeof buf - 1, 0);
    ::close(fd_);
    fd_ = -1;
    throw std::runtime_error("another pipeflow process (pid " + std::string(buf) +
                             ") is running campaigns on " + db_path +
                             "; wait for it, or stop it (Ctrl-C) and use `pipeflow resume`");
  }
  const std::string pid = std::to_string(getpid());
  [[maybe_unused]] auto t = ftruncate(fd_, 0);
  [[maybe_unused]] auto w = pwrite(fd_, pid.data(), pid.size(), 0);
}

RunLock::~RunLock() {
  if (fd_ >= 0) ::close(fd_);  // closing releases the flock
}

// ------------------------------------------------------------------------------ the writer
namespace {

/// The single writer: one thread owns the Store; workers hand it jobs.
class Writer {
 public:
  explicit Writer(db::Store& store) : store_(store), thread_([this] { loop(); }) {}
  ~Writer() {
    {
      std::lock_guard<std::mutex> g(m_);
      closing_ = true;
    }
    cv_.notify_all();
    thread_.join();
  }
  /// Queues a job; the returned future carries its result (or exception).
  template <class F>
  auto submit(F f) -> std::future<decltype(f(std::declval<db::Store&>()))> {
    using R = decltype(f(std::declval<db::Store&>()));
    auto task = std::make_shared<std::packaged_task<R(db::Store&)>>(std::move(f));
    auto fut = task->get_future();
    {
      std::lock_guard<std::mutex> g(m_);
      jobs_.emplace_back([task](db::Store& s) { (*task)(s); });
    }
    cv_.notify_one();
    return fut;
  }

 private:
  void loop() {
    while (true) {
      std::function<void(db::Store&)> job;
      {
        std::unique_lock<std::mutex> g(m_);
        cv_.wait(g, [this] { return closing_ || !jobs_.empty(); });
        if (jobs_.empty()) return;
        job = std::move(jobs_.front());
        jobs_.pop_front();
      }
      job(store_);
    }
  }
  db::Store& store_;
  std::mutex m_;
  std::condition_variable cv_;
  std::deque<std::function<void(db::Store&)>> jobs_;
  bool closing_ = false;
  std::thread thread_;
};

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

}  // namespace

db::RunResults results_of(const SceneRunner& r, const Scene& scene) {
  db::RunResults out;
  const RunSummary s = r.summary();
  out.scalars = {{"mass_flux_mean", s.mass_flux.mean},
                 {"mass_flux_stderr", s.mass_flux.stderr_},
                 {"mass_flux_final", s.mass_flux_final},
                 {"max_overlap_ratio", s.max_overlap_ratio},
                 {"particles", static_cast<double>(s.particles)},
                 {"texture_spheres", static_cast<double>(s.texture_spheres)},
                 {"total_mass", s.total_mass},
                 {"sim_time", s.sim_time},
                 {"dt", s.dt},
                 {"steps", static_cast<double>(s.steps)},
                 {"achieved_volume_fraction", s.achieved_volume_fraction},
                 {"dissipation_a_n", s.dissipation_a_n}};
  out.stop_reason = s.stop_reason;
  out.wall_seconds = s.wall_seconds;
  out.engine_version = kEngineVersion;
  const auto& samples = r.recorder().samples;
  auto column = [&](const char* name, auto get) {
    db::SeriesColumn c{name, {}};
    c.values.reserve(samples.size());
    for (const auto& x : samples) c.values.push_back(static_cast<double>(get(x)));
    out.series.push_back(std::move(c));
  };
  column("time", [](const Sample& x) { return x.time; });
  column("mass_flux", [](const Sample& x) { return x.mass_flux; });
  column("momentum_z", [](const Sample& x) { return x.momentum_z; });
  column("kinetic_translational", [](const Sample& x) { return x.kinetic_translational; });
  column("kinetic_rotational", [](const Sample& x) { return x.kinetic_rotational; });
  column("pair_contacts", [](const Sample& x) { return x.pair_contacts; });
  column("wall_contacts", [](const Sample& x) { return x.wall_contacts; });
  column("texture_contacts", [](const Sample& x) { return x.texture_contacts; });
  column("max_overlap_ratio", [](const Sample& x) { return x.max_overlap_ratio; });
  column("wall_force_z", [](const Sample& x) { return x.wall_force_z; });
  column("wall_impulse_z", [](const Sample& x) { return x.wall_impulse_z; });
  const DensityMaps& m = r.recorder().maps;
  for (int sp = 0; sp < m.species; ++sp) {
    db::SpaceTimeMap map;
    map.name = "density_s" + std::to_string(sp);
    map.rows = static_cast<int>(m.times.size());
    map.cols = m.bins;
    map.t0 = m.times.empty() ? 0 : m.times.front();
    map.dt = static_cast<double>(scene.sample_every_steps()) * scene.time.dt;  // actual row spacing
    map.z0 = 0.5 * m.bin_width;
    map.dz = m.bin_width;
    for (std::size_t row = 0; row < m.times.size(); ++row)
      for (int b = 0; b < m.bins; ++b) map.data.push_back(m.at(row, sp, b));
    out.maps.push_back(std::move(map));
  }
  // Derived results (flux trend, regime, wave speed, segregation, texture frequency), the same
  // function `pipeflow analyze` recomputes them with (docs/analysis.md).
  for (const auto& [name, value] : analyze_stored_run(scene, out.series, out.maps, out.scalars, out.stop_reason))
    out.scalars[name] = value;
  return out;
}

namespace {

struct Progress {
  std::atomic<long> done{0}, failed{0}, running{0};
  std::atomic<long long> particle_steps{0};  // done in this process
  long total = 0;
  double total_work = 0;  // particle-steps of all runs to do in this process
};

}  // namespace

// ------------------------------------------------------------------------------ the pool
SchedulerReport run_campaign(const std::string& db_path, const std::string& campaign,
                             const SchedulerOptions& opt) {
  db::Store store = db::Store::open(db_path, false);
  store.requeue_running(campaign);  // we hold the lock: anything "running" is stale
  store.requeue_failed(opt.max_attempts, campaign);
  std::vector<db::RunInfo> todo = store.runs(campaign, db::kPending);
  SchedulerReport report;
  if (opt.max_runs >= 0 && static_cast<long>(todo.size()) > opt.max_runs) todo.resize(static_cast<std::size_t>(opt.max_runs));
  Progress prog;
  prog.total = static_cast<long>(todo.size());
  for (const auto& r : todo) {
    try {
      const Scene sc = scene_from_json(parse_json_text(r.params_json, "run " + r.run_id));
      double n = 0;
      for (auto c : sc.grain_counts()) n += static_cast<double>(c);
      prog.total_work += n * static_cast<double>(sc.total_steps());
    } catch (const std::exception&) {
      // reported (and the run marked failed) when the worker reaches it
    }
  }
  const int threads = opt.threads > 0 ? opt.threads
                                      : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  std::fprintf(stderr, "pipeflow: %zu runs to do on %d threads (database %s)\n", todo.size(), threads,
               db_path.c_str());
  if (todo.empty()) return report;

  // A results database that cannot be written (disk full, read-only, I/O error, another writer
  // holding it past the busy timeout) stops the whole campaign, like Ctrl-C: the other runs' work
  // could not be saved either (tests/faults/faults.py disk-full: the scheduler used to compute every
  // remaining run to the end and mark runs failed, using up their attempts). The runs in hand are
  // not at fault: none is marked failed; a run whose state cannot be written stays `running` in the
  // file, and the next `resume` continues it from its last checkpoint. Reported once. Declared
  // before the writer, whose jobs use it.
  std::atomic<bool> store_broken{false};
  auto store_failed = [&](const std::string& id, const char* what, const std::exception& e) {
    if (store_broken.exchange(true)) return;
    std::fprintf(stderr,
                 "\npipeflow: error: run %s: %s: results database error: %s\n"
                 "pipeflow: stopping all runs; free space or fix the file, then: pipeflow resume --db %s\n",
                 id.c_str(), what, e.what(), db_path.c_str());
  };
  auto halted = [&] { return stop_requested() || store_broken.load(); };
  Writer writer(store);
  std::atomic<bool> reporter_stop{false};
  std::mutex report_m;
  const auto t_start = Clock::now();
  std::thread reporter([&] {
    auto last = Clock::now();
    while (!reporter_stop.load()) {
      std::this_thread::sleep_for(std::chrono::milliseconds(250));
      const double every = opt.live ? 1.0 : opt.log_every;
      if (since(last) < every && !reporter_stop.load()) continue;
      last = Clock::now();
      const double el = since(t_start);
      const double rate = static_cast<double>(prog.particle_steps.load()) / std::max(el, 1e-9);
      const double left = prog.total_work - static_cast<double>(prog.particle_steps.load());
      char line[256];
      std::snprintf(line, sizeof line, "done %ld/%ld, running %ld, failed %ld, %.3g particle-steps/s, ETA %s",
                    prog.done.load(), prog.total, prog.running.load(), prog.failed.load(), rate,
                    rate > 0 ? eta_text(left / rate).c_str() : "?");
      if (opt.live) std::fprintf(stderr, "\r\033[K%s", line);
      else std::fprintf(stderr, "pipeflow: %s\n", line);
    }
    if (opt.live) std::fprintf(stderr, "\n");
  });

  // Logs a failed asynchronous write instead of losing it silently; a failed checkpoint (fatal)
  // also stops the campaign (see store_broken), a failed progress update is only a warning.
  auto logged = [&store_failed](const std::string& id, const char* what, bool fatal,
                                std::function<void(db::Store&)> f) {
    return [id, what, fatal, &store_failed, f = std::move(f)](db::Store& s) {
      try {
        f(s);
      } catch (const std::exception& e) {
        if (fatal) store_failed(id, what, e);
        else std::fprintf(stderr, "\npipeflow: warning: run %s: %s failed: %s\n", id.c_str(), what, e.what());
      }
    };
  };
  auto count = [&](long SchedulerReport::*field) {
    std::lock_guard<std::mutex> g(report_m);
    ++(report.*field);
  };
  auto work = [&](std::size_t k) {
    const db::RunInfo& info = todo[k];
    if (halted()) return count(&SchedulerReport::skipped);
    bool claimed = false;
    try {
      const Scene scene = scene_from_json(parse_json_text(info.params_json, "run " + info.run_id));
      claimed = writer.submit([id = info.run_id](db::Store& s) { return s.claim(id); }).get();
      if (!claimed) return count(&SchedulerReport::skipped);
      ++prog.running;
      std::string warning;
      auto ck = writer.submit([id = info.run_id, &warning](db::Store& s) { return s.latest_checkpoint(id, &warning); }).get();
      if (!warning.empty()) std::fprintf(stderr, "\npipeflow: warning: run %s: %s\n", info.run_id.c_str(), warning.c_str());
      std::unique_ptr<SceneRunner> runner;
      if (ck) {
        try {
          runner = std::make_unique<SceneRunner>(scene, ck->blob);
        } catch (const std::exception& e) {
          std::fprintf(stderr, "\npipeflow: warning: run %s: checkpoint unusable (%s); restarting it\n",
                       info.run_id.c_str(), e.what());
        }
      }
      if (!runner) runner = std::make_unique<SceneRunner>(scene);
      const double n = static_cast<double>(runner->particles());
      auto last_ck = Clock::now(), last_progress = Clock::now();
      std::int64_t counted = runner->engine().step_count();
      bool interrupted = false;
      while (runner->advance()) {
        const std::int64_t now = runner->engine().step_count();
        prog.particle_steps += static_cast<long long>(n * static_cast<double>(now - counted));
        counted = now;
        if (halted()) {
          interrupted = true;
          break;
        }
        if (since(last_ck) >= opt.checkpoint_every) {
          writer.submit(logged(info.run_id, "checkpoint", true, [id = info.run_id, now, b = runner->checkpoint()](db::Store& s) {
            s.save_checkpoint(id, now, b);
          }));
          last_ck = Clock::now();
        }
        if (since(last_progress) >= 2.0) {
          writer.submit(logged(info.run_id, "progress", false, [id = info.run_id, p = runner->progress()](db::Store& s) {
            s.set_progress(id, p);
          }));
          last_progress = Clock::now();
        }
      }
      if (interrupted) {
        const std::int64_t step = runner->engine().step_count();
        writer.submit([id = info.run_id, step, b = runner->checkpoint()](db::Store& s) {
          s.save_checkpoint(id, step, b);
          s.release(id);  // back to pending; an interruption is not a failed attempt
        }).get();
        --prog.running;
        return count(&SchedulerReport::interrupted);
      }
      writer.submit([id = info.run_id, res = results_of(*runner, scene)](db::Store& s) { s.finish(id, res); }).get();
      --prog.running;
      ++prog.done;
      count(&SchedulerReport::done);
    } catch (const db::StoreError& e) {
      // The results database failed (claim, checkpoint, finish, ...), not the run: stop the
      // campaign; the run is left to `resume` (see store_broken).
      if (claimed) --prog.running;
      store_failed(info.run_id, "writing its state", e);
      count(&SchedulerReport::failed);
    } catch (const std::exception& e) {
      const std::string what = e.what();
      std::fprintf(stderr, "\npipeflow: run %s failed: %s\n", info.run_id.c_str(), what.c_str());
      if (claimed) {
        --prog.running;
        try {
          writer.submit([id = info.run_id, what](db::Store& s) { s.fail(id, what); }).get();
        } catch (const std::exception& e2) {
          std::fprintf(stderr, "pipeflow: could not record the failure of run %s: %s\n", info.run_id.c_str(), e2.what());
          store_failed(info.run_id, "recording its failure", e2);
        }
      }
      ++prog.failed;
      count(&SchedulerReport::failed);
    }
  };

  struct JoinReporter {  // joins the reporter however this function is left
    std::atomic<bool>& stop;
    std::thread& t;
    ~JoinReporter() {
      stop = true;
      if (t.joinable()) t.join();
    }
  } join_reporter{reporter_stop, reporter};
  {
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
    tbb::task_arena arena(threads);
    arena.execute([&] {
      tbb::task_group tg;
      for (std::size_t k = 0; k < todo.size(); ++k) tg.run([&, k] { work(k); });
      tg.wait();
    });
  }
  return report;
}

}  // namespace pipeflow
