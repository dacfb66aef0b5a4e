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
#include <optional>
#include <thread>

#include "sweep/process_deaths.hpp"
#include "sweep/run_driver.hpp"
#include "sweep/run_ledger.hpp"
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
void clear_stop_requests() { g_signals.store(0); }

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
  // The file also keeps the death ledger of poison runs (sweep/process_deaths.hpp): what the
  // previous holder left is read before this holder writes its pid.
  std::string text;
  char buf[4096];
  for (off_t at = 0;;) {
    const ssize_t n = pread(fd_, buf, sizeof buf, at);
    if (n <= 0) break;
    text.append(buf, static_cast<std::size_t>(n));
    at += n;
  }
  hold_lock_record(fd_, parse_lock_record(text));
}

RunLock::~RunLock() {
  if (fd_ < 0) return;
  release_lock_record();
  ::close(fd_);  // closing releases the flock
}

// ------------------------------------------------------------------------------ the writer
namespace {

/// The single writer: one thread owns the ledger (and its Store); workers hand it jobs.
class Writer {
 public:
  explicit Writer(RunLedger& ledger) : ledger_(ledger), thread_([this] { loop(); }) {}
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
  auto submit(F f) -> std::future<decltype(f(std::declval<RunLedger&>()))> {
    using R = decltype(f(std::declval<RunLedger&>()));
    auto task = std::make_shared<std::packaged_task<R(RunLedger&)>>(std::move(f));
    auto fut = task->get_future();
    {
      std::lock_guard<std::mutex> g(m_);
      jobs_.emplace_back([task](RunLedger& l) { (*task)(l); });
    }
    cv_.notify_one();
    return fut;
  }

 private:
  void loop() {
    while (true) {
      std::function<void(RunLedger&)> job;
      {
        std::unique_lock<std::mutex> g(m_);
        cv_.wait(g, [this] { return closing_ || !jobs_.empty(); });
        if (jobs_.empty()) return;
        job = std::move(jobs_.front());
        jobs_.pop_front();
      }
      job(ledger_);
    }
  }
  RunLedger& ledger_;
  std::mutex m_;
  std::condition_variable cv_;
  std::deque<std::function<void(RunLedger&)>> jobs_;
  bool closing_ = false;
  std::thread thread_;
};

}  // namespace

namespace {

/// One process's local campaign: the queue, the writer that owns the ledger, the progress line.
class LocalCampaign {
 public:
  LocalCampaign(RunLedger& ledger, std::vector<QueuedRun> queue, const SchedulerOptions& opt)
      : ledger_(ledger), before_(ledger.report()), queue_(std::move(queue)), opt_(opt), writer_(ledger) {
    for (const QueuedRun& q : queue_) {
      double grains = 0;
      for (auto c : q.scene.grain_counts()) grains += static_cast<double>(c);
      total_work_ += grains * static_cast<double>(q.scene.total_steps());
    }
  }

  /// Runs the queue on `threads` engines; the progress line goes on meanwhile.
  void run(int threads) {
    std::thread reporter([this] { report_progress(); });
    struct JoinReporter {  // joins the reporter however this function is left
      LocalCampaign& c;
      std::thread& t;
      ~JoinReporter() {
        c.reporter_stop_ = true;
        if (t.joinable()) t.join();
      }
    } join_reporter{*this, reporter};
    threads_ = threads;
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
    tbb::task_arena arena(threads);
    arena.execute([&] {
      tbb::task_group tg;
      for (std::size_t k = 0; k < queue_.size(); ++k) tg.run([this, k] { run_one(queue_[k]); });
      tg.wait();
    });
  }

 private:
  // A results database that cannot be written stops the whole campaign, like Ctrl-C
  // (RunLedger::store_failed).
  bool halted() const { return stop_requested() || ledger_.broken(); }

  /// The writer's sink for one run: checkpoints and progress go to the ledger asynchronously; a
  /// failed checkpoint stops the campaign, a failed progress update only warns.
  class StoreSink : public RunSink {
   public:
    StoreSink(LocalCampaign& c, const std::string& id) : c_(c), id_(id) {}
    void checkpoint(std::int64_t step, std::vector<std::uint8_t> blob) override {
      c_.writer_.submit([id = id_, step, b = std::move(blob)](RunLedger& l) {
        try {
          l.checkpoint(id, step, b);
        } catch (const std::exception& e) {
          l.store_failed(id, "checkpoint", e);
        }
      });
    }
    void progress(double fraction) override {
      c_.writer_.submit([id = id_, fraction](RunLedger& l) { l.progress(id, fraction); });
    }
    void advanced(double particle_steps) override { c_.particle_steps_ += static_cast<long long>(particle_steps); }
    int threads() override {
      const bool waiting = c_.started_.load() < static_cast<long>(c_.queue_.size());
      return threads_per_run(c_.threads_, c_.running_.load(), waiting);
    }

   private:
    LocalCampaign& c_;
    const std::string id_;
  };

  void run_one(const QueuedRun& q) {
    const std::string& id = q.info.run_id;
    ++started_;
    if (halted()) return ledger_.count(&SchedulerReport::skipped);
    std::optional<ClaimedRun> claimed;
    try {
      claimed = writer_.submit([&id](RunLedger& l) { return l.claim(id); }).get();
    } catch (const db::StoreError& e) {
      return ledger_.store_failed(id, "writing its state", e);  // left to `resume`
    }
    if (!claimed) return;  // another process had it
    ++running_;
    run_claimed(q, *claimed);
  }

  /// Drives a claimed run to its end and writes how it ended: saved, interrupted or failed.
  void run_claimed(const QueuedRun& q, const ClaimedRun& claimed) {
    const std::string& id = q.info.run_id;
    try {
      StoreSink sink(*this, id);
      RunEnd end = drive_run(id, q.scene, claimed.checkpoint ? claimed.checkpoint->blob : std::vector<std::uint8_t>{},
                             opt_, [this] { return halted(); }, sink);
      writer_.submit([&id, &end](RunLedger& l) {
        if (end.finished) l.save(id, end.results);
        else l.interrupt(id, end.step, end.checkpoint);
      }).get();
      --running_;
    } catch (const db::StoreError& e) {
      // The results database failed (checkpoint, save, ...), not the run: stop the campaign; the
      // run is left to `resume` (RunLedger::store_failed).
      --running_;
      ledger_.store_failed(id, "writing its state", e);
    } catch (const std::exception& e) {
      --running_;
      try {
        writer_.submit([&id, what = std::string(e.what())](RunLedger& l) { l.record_failure(id, what); }).get();
      } catch (const std::exception& e2) {
        std::fprintf(stderr, "pipeflow: could not record the failure of run %s: %s\n", id.c_str(), e2.what());
        ledger_.store_failed(id, "recording its failure", e2);
      }
    }
  }

  /// A progress line every opt.log_every seconds (live: every second, in place).
  void report_progress() {
    using Clock = std::chrono::steady_clock;
    auto since = [](Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); };
    const auto t_start = Clock::now();
    auto last = Clock::now();
    while (!reporter_stop_.load()) {
      std::this_thread::sleep_for(std::chrono::milliseconds(250));
      const double every = opt_.live ? 1.0 : opt_.log_every;
      if (since(last) < every && !reporter_stop_.load()) continue;
      last = Clock::now();
      const double rate = static_cast<double>(particle_steps_.load()) / std::max(since(t_start), 1e-9);
      const double left = total_work_ - static_cast<double>(particle_steps_.load());
      const SchedulerReport now = ledger_.report();  // this pool's runs: the tally since it began
      char line[256];
      std::snprintf(line, sizeof line, "done %ld/%zu, running %ld, failed %ld, %.3g particle-steps/s, ETA %s",
                    now.done - before_.done, queue_.size(), running_.load(), now.failed - before_.failed, rate,
                    rate > 0 ? eta_text(left / rate).c_str() : "?");
      if (opt_.live) std::fprintf(stderr, "\r\033[K%s", line);
      else std::fprintf(stderr, "pipeflow: %s\n", line);
    }
    if (opt_.live) std::fprintf(stderr, "\n");
  }

  RunLedger& ledger_;
  const SchedulerReport before_;  ///< the ledger's tally when this pool began
  const std::vector<QueuedRun> queue_;
  const SchedulerOptions opt_;
  Writer writer_;
  std::atomic<long> running_{0};
  std::atomic<long> started_{0};  ///< runs taken from the queue (threads_per_run: are any waiting?)
  int threads_ = 1;
  std::atomic<long long> particle_steps_{0};  // done in this process
  double total_work_ = 0;                     // particle-steps of all runs to do in this process
  std::atomic<bool> reporter_stop_{false};
};

}  // namespace

// ------------------------------------------------------------------------------ the pool
void run_campaign(RunLedger& ledger, const std::string& campaign, const SchedulerOptions& opt) {
  std::vector<QueuedRun> queue = prepare_queue(ledger, campaign, opt);
  const int threads = engine_threads(opt);
  SchedulerOptions with_snapshots = opt;
  with_snapshots.snapshot_db = ledger.db_path();
  std::fprintf(stderr, "pipeflow: %zu runs to do on %d threads (database %s)\n", queue.size(), threads,
               ledger.db_path().c_str());
  if (queue.empty()) return;
  LocalCampaign(ledger, std::move(queue), with_snapshots).run(threads);
}

SchedulerReport run_campaign(const std::string& db_path, const std::string& campaign, const SchedulerOptions& opt) {
  db::Store store = db::Store::open(db_path);
  RunLedger ledger(store, db_path);
  run_campaign(ledger, campaign, opt);
  return ledger.report();
}

}  // namespace pipeflow
