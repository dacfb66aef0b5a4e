// The MPI mode (see mpi_campaign.hpp). Only the main thread of each rank calls MPI
// (MPI_THREAD_FUNNELED); every send is non-blocking (MPI_Isend, buffers kept until MPI_Test says
// done) and every receive is polled (MPI_Iprobe), so two ranks sending large messages (a run with
// its checkpoint, a checkpoint back) to each other cannot deadlock.
//
// Protocol (tags below; payloads encoded with sweep/wire.hpp):
//   worker -> 0  REQUEST                      whenever it has an idle engine slot and may ask
//   0 -> worker  RUN(id, params, checkpoint)  the run is claimed (running) in the database
//                NONE                         nothing left (or stopping): ask no more
//                STOP                         Ctrl-C / database error on rank 0: checkpoint and stop
//   worker -> 0  CHECKPOINT(id, step, blob)   save_checkpoint
//                PROGRESS(id, fraction)       set_progress
//                RESULT(id, results)          finish (one transaction: results + done)
//                FAILED(id, error)            fail (retried by a later run/resume)
//                INTERRUPTED(id, step, blob)  save_checkpoint + release (back to pending)
//                RELEASE(id)                  a RUN that arrived after STOP: release
//                BYE                          no engine left and no request open
//   0 -> worker  BYE(died)                    at the end, to every rank that said BYE: nothing more
//                                             will come; died = 1: a rank died, skip MPI_Finalize
#include "sweep/mpi_campaign.hpp"

#include <mpi.h>
#include <tbb/global_control.h>
#include <tbb/task_arena.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <deque>
#include <functional>
#include <list>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <thread>
#include <utility>
#include <vector>

#include "db/store.hpp"
#include "engine/scene_error.hpp"
#include "sweep/scene_run.hpp"
#include "sweep/wire.hpp"

namespace pipeflow {

bool mpi_built() { return true; }

namespace {

enum Tag : int {
  kRequest = 1, kRun, kNone, kStop, kCheckpoint, kProgress, kResult, kFailed, kInterrupted, kRelease, kBye, kAlive
};

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }
void nap() { std::this_thread::sleep_for(std::chrono::milliseconds(2)); }

void check(int rc, const char* what) {
  if (rc == MPI_SUCCESS) return;
  char text[MPI_MAX_ERROR_STRING];
  int n = 0;
  MPI_Error_string(rc, text, &n);
  throw std::runtime_error(std::string("MPI: ") + what + ": " + std::string(text, static_cast<std::size_t>(n)));
}

/// MPI_Init_thread .. MPI_Finalize. Errors are returned (and thrown), not fatal, on MPI_COMM_WORLD.
class MpiSession {
 public:
  MpiSession() {
    int provided = 0;
    check(MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided), "MPI_Init_thread");
    MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN);
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
    if (provided < MPI_THREAD_FUNNELED) {
      MPI_Finalize();
      throw std::runtime_error("MPI: the library does not support MPI_THREAD_FUNNELED");
    }
  }
  /// MPI_Finalize waits for every rank of the job; after a rank has died (mpirun --enable-recovery)
  /// it can wait for ever, so the survivors then leave without it (all results are written by then).
  ~MpiSession() {
    if (finalize_) MPI_Finalize();
  }
  void skip_finalize() { finalize_ = false; }
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
  int rank() const { return rank_; }
  int size() const { return size_; }

 private:
  int rank_ = 0, size_ = 1;
  bool finalize_ = true;
};

/// Non-blocking sends whose buffers live until they complete.
class Outbox {
 public:
  void send(int dest, Tag tag, wire::Bytes bytes = {}) {
    pending_.push_back({MPI_REQUEST_NULL, dest, std::move(bytes)});
    auto& p = pending_.back();
    static std::uint8_t dummy = 0;
    check(MPI_Isend(p.bytes.empty() ? &dummy : p.bytes.data(), static_cast<int>(p.bytes.size()), MPI_BYTE, dest,
                    tag, MPI_COMM_WORLD, &p.request),
          "MPI_Isend");
  }
  void progress() {
    for (auto it = pending_.begin(); it != pending_.end();) {
      int done = 0;
      check(MPI_Test(&it->request, &done, MPI_STATUS_IGNORE), "MPI_Test");
      it = done ? pending_.erase(it) : std::next(it);
    }
  }
  void drain() {
    for (progress(); !pending_.empty(); progress()) nap();
  }
  /// Sends to a rank taken for dead are never waited for (their buffers are kept, unused).
  void abandon(int dest) {
    for (auto it = pending_.begin(); it != pending_.end();) {
      if (it->dest == dest) abandoned_.splice(abandoned_.end(), pending_, it++);
      else ++it;
    }
  }

 private:
  struct Pending {
    MPI_Request request;
    int dest;
    wire::Bytes bytes;
  };
  std::list<Pending> pending_, abandoned_;
};

struct Message {
  int source = 0, tag = 0;
  wire::Bytes bytes;
};

/// A message from `source` (MPI_ANY_SOURCE: anyone) if one has arrived.
bool poll(int source, Message& m) {
  int flag = 0;
  MPI_Status st;
  check(MPI_Iprobe(source, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &st), "MPI_Iprobe");
  if (!flag) return false;
  int n = 0;
  check(MPI_Get_count(&st, MPI_BYTE, &n), "MPI_Get_count");
  m.source = st.MPI_SOURCE;
  m.tag = st.MPI_TAG;
  m.bytes.assign(static_cast<std::size_t>(std::max(n, 1)), 0);
  check(MPI_Recv(m.bytes.data(), n, MPI_BYTE, m.source, m.tag, MPI_COMM_WORLD, MPI_STATUS_IGNORE), "MPI_Recv");
  m.bytes.resize(static_cast<std::size_t>(n));
  return true;
}

// ------------------------------------------------------------------------------ rank 0
/// Serves the workers until every one has said BYE (or is taken for dead): hands out `queue`
/// (claiming each run in `store`) and writes what comes back. With store == nullptr (rank 0 could
/// not prepare) it only sends the workers home.
///
/// A request is answered with RUN when a run is queued, with NONE once nothing is queued and no
/// run is out (or when stopping); until then it waits, because a run out on a worker that dies
/// comes back to the queue. A worker silent for opt.worker_timeout seconds (workers send a
/// heartbeat every second) is taken for dead: its runs go back to pending and to the queue, and
/// are handed out again from their last checkpoints. This needs the MPI launcher to keep the job
/// alive when a rank dies (Open MPI: mpirun --enable-recovery); otherwise the launcher ends the
/// job and `resume` continues it (docs/cluster.md).
SchedulerReport coordinate(int workers, db::Store* store, std::deque<db::RunInfo> queue, const std::string& db_path,
                           const SchedulerOptions& opt, bool* a_rank_died = nullptr) {
  SchedulerReport report;
  Outbox out;
  const long total = static_cast<long>(queue.size());
  int active = workers;
  const auto n = static_cast<std::size_t>(workers) + 1;
  std::vector<bool> gone(n, false), dead(n, false), told_to_stop(n, false);  // said BYE / taken for dead
  std::vector<Clock::time_point> heard(n, Clock::now());
  std::map<std::string, std::pair<int, db::RunInfo>> out_on;  // runs handed out: run id -> (rank, run)
  std::deque<int> waiting;                                     // ranks whose request is not answered yet
  std::vector<int> said_bye;  // acknowledged at the end, when it is known whether a rank died
  bool died = false;
  bool stop_sent = false, broken = false;
  auto halted = [&] { return stop_requested() || broken; };
  auto store_failed = [&](const std::string& id, const char* what, const std::exception& e) {
    if (broken) return;
    broken = true;
    std::fprintf(stderr,
                 "\npipeflow: error: run %s: %s: results database error: %s\n"
                 "pipeflow: stopping all runs; free space or fix the file, then: pipeflow resume --db %s\n",
                 id.c_str(), what, e.what(), db_path.c_str());
  };
  // Sends `worker` the next runnable run of the queue; false if the queue has none.
  auto hand_out = [&](int worker) {
    while (store && !halted() && !queue.empty()) {
      db::RunInfo info = std::move(queue.front());
      queue.pop_front();
      try {
        scene_from_json(parse_json_text(info.params_json, "run " + info.run_id));  // as the local scheduler
      } catch (const std::exception& e) {
        std::fprintf(stderr, "\npipeflow: run %s failed: %s\n", info.run_id.c_str(), e.what());
        ++report.failed;
        continue;
      }
      try {
        if (!store->claim(info.run_id)) {
          ++report.skipped;
          continue;
        }
        std::string warning;
        const auto ck = store->latest_checkpoint(info.run_id, &warning);
        if (!warning.empty()) std::fprintf(stderr, "pipeflow: warning: run %s: %s\n", info.run_id.c_str(), warning.c_str());
        if (ck)  // one line per run handed out: which rank has it (for the cluster log)
          std::fprintf(stderr, "pipeflow: run %s resumes from its checkpoint at step %lld on rank %d\n",
                       info.run_id.c_str(), static_cast<long long>(ck->step), worker);
        else
          std::fprintf(stderr, "pipeflow: run %s starts on rank %d\n", info.run_id.c_str(), worker);
        wire::Writer w;
        w.str(info.run_id).str(info.params_json).bytes(ck ? ck->blob : wire::Bytes{});
        out.send(worker, kRun, w.take());
        const std::string id = info.run_id;
        out_on[id] = {worker, std::move(info)};
        return true;
      } catch (const db::StoreError& e) {
        store_failed(info.run_id, "claiming it", e);
        ++report.failed;
      }
    }
    return false;
  };
  auto answer_waiting = [&] {
    while (!waiting.empty()) {
      if (!halted() && hand_out(waiting.front())) {
        waiting.pop_front();
        continue;
      }
      if (!halted() && !out_on.empty()) return;  // a run out may come back; let them wait
      for (int w : waiting) out.send(w, kNone);
      waiting.clear();
    }
  };
  auto returned = [&](const std::string& id) { out_on.erase(id); };
  auto take_for_dead = [&](int w) {
    dead[static_cast<std::size_t>(w)] = true;
    gone[static_cast<std::size_t>(w)] = true;
    died = true;
    --active;
    out.abandon(w);
    waiting.erase(std::remove(waiting.begin(), waiting.end(), w), waiting.end());
    std::string ids;
    for (auto it = out_on.begin(); it != out_on.end();) {
      if (it->second.first != w) {
        ++it;
        continue;
      }
      ids += " " + it->first;
      try {
        if (!broken) store->release(it->first);  // back to pending, the attempt given back
      } catch (const db::StoreError& e) {
        store_failed(it->first, "releasing it", e);
      }
      queue.push_front(std::move(it->second.second));
      it = out_on.erase(it);
    }
    std::fprintf(stderr,
                 "\npipeflow: error: rank %d silent for %.0f s: taken for dead; its runs go to other ranks from "
                 "their last checkpoints:%s\n",
                 w, opt.worker_timeout, ids.empty() ? " (none)" : ids.c_str());
  };

  const auto t_start = Clock::now();
  auto last_log = Clock::now();
  while (active > 0) {
    out.progress();
    if (halted() && !stop_sent) {
      for (int w = 1; w <= workers; ++w)  // a worker whose BYE is on its way drops it (it waits for ours)
        if (!gone[static_cast<std::size_t>(w)]) out.send(w, kStop);
      stop_sent = true;
    }
    answer_waiting();
    if (since(last_log) >= opt.log_every && total > 0) {
      last_log = Clock::now();
      std::fprintf(stderr, "pipeflow: done %ld/%ld, out on workers %zu, failed %ld, %s elapsed\n", report.done, total,
                   out_on.size(), report.failed, eta_text(since(t_start)).c_str());
    }
    Message m;
    if (!poll(MPI_ANY_SOURCE, m)) {
      // Only with nothing left to read (a busy rank 0 has not missed anyone's heartbeat).
      for (int w = 1; w <= workers; ++w)
        if (!gone[static_cast<std::size_t>(w)] && since(heard[static_cast<std::size_t>(w)]) > opt.worker_timeout)
          take_for_dead(w);
      nap();
      continue;
    }
    const auto src = static_cast<std::size_t>(m.source);
    heard[src] = Clock::now();
    if (dead[src]) {  // it was not dead after all: stop it and ignore its results (its runs went elsewhere)
      if (!told_to_stop[src]) out.send(m.source, kStop);
      told_to_stop[src] = true;
      if (m.tag == kRequest) out.send(m.source, kNone);
      if (m.tag == kBye) out.send(m.source, kBye, wire::Writer().i64(1).take());
      continue;
    }
    wire::Reader rd(m.bytes, "message from rank " + std::to_string(m.source));
    std::string id;
    try {
      switch (m.tag) {
        case kAlive:
          break;
        case kRequest:
          waiting.push_back(m.source);
          break;
        case kCheckpoint: {
          id = rd.str();
          const std::int64_t step = rd.i64();
          const wire::Bytes blob = rd.bytes();
          rd.expect_end();
          if (!broken) store->save_checkpoint(id, step, blob);
          break;
        }
        case kProgress: {
          id = rd.str();
          const double p = rd.f64();
          try {
            if (!broken) store->set_progress(id, p);
          } catch (const db::StoreError& e) {
            std::fprintf(stderr, "\npipeflow: warning: run %s: progress failed: %s\n", id.c_str(), e.what());
          }
          break;
        }
        case kResult: {
          id = rd.str();
          const db::RunResults res = rd.results();
          rd.expect_end();
          returned(id);
          if (broken) {
            ++report.failed;  // as the local scheduler: not written, left `running` for resume
            break;
          }
          store->finish(id, res);
          ++report.done;
          break;
        }
        case kFailed: {
          id = rd.str();
          const std::string what = rd.str();
          returned(id);
          std::fprintf(stderr, "\npipeflow: run %s failed (rank %d): %s\n", id.c_str(), m.source, what.c_str());
          ++report.failed;
          if (!broken) store->fail(id, what);
          break;
        }
        case kInterrupted: {
          id = rd.str();
          const std::int64_t step = rd.i64();
          const wire::Bytes blob = rd.bytes();
          rd.expect_end();
          returned(id);
          ++report.interrupted;
          if (!broken) {
            store->save_checkpoint(id, step, blob);
            store->release(id);  // back to pending; an interruption is not a failed attempt
          }
          break;
        }
        case kRelease:
          id = rd.str();
          returned(id);
          if (!broken) store->release(id);
          break;
        case kBye:
          gone[src] = true;
          said_bye.push_back(m.source);
          --active;
          break;
        default:
          throw std::runtime_error("unknown message tag " + std::to_string(m.tag) + " from rank " + std::to_string(m.source));
      }
    } catch (const db::StoreError& e) {
      // The results database failed, not the run: stop everything (as the local scheduler).
      store_failed(id, "writing its state", e);
      if (m.tag == kResult) ++report.failed;
    } catch (const std::runtime_error& e) {
      // A malformed message: a bug or a mismatched binary on another node. Stop cleanly.
      std::fprintf(stderr, "\npipeflow: error: %s; stopping all runs\n", e.what());
      broken = true;
    }
  }
  if (store && !queue.empty() && !halted()) {  // every worker died: the rest waits for `resume`
    std::fprintf(stderr, "\npipeflow: error: no worker rank left; %zu runs stay pending\n", queue.size());
    report.interrupted += static_cast<long>(queue.size());
  }
  for (int w : said_bye) out.send(w, kBye, wire::Writer().i64(died ? 1 : 0).take());  // 1: skip MPI_Finalize
  out.drain();
  if (a_rank_died) *a_rank_died = died;
  return report;
}

// ------------------------------------------------------------------------------ workers
/// Messages from the engine threads to the worker's main (MPI) thread.
class Mailbox {
 public:
  void post(Tag tag, wire::Bytes b) {
    std::lock_guard<std::mutex> g(m_);
    q_.emplace_back(tag, std::move(b));
  }
  std::deque<std::pair<Tag, wire::Bytes>> take() {
    std::lock_guard<std::mutex> g(m_);
    return std::exchange(q_, {});
  }
  bool empty() {
    std::lock_guard<std::mutex> g(m_);
    return q_.empty();
  }

 private:
  std::mutex m_;
  std::deque<std::pair<Tag, wire::Bytes>> q_;
};

/// One run on an engine thread, from its checkpoint if it has one; everything goes to `mail`.
void run_engine(int rank, const std::string& id, const std::string& params, const wire::Bytes& checkpoint,
                const SchedulerOptions& opt, const std::function<bool()>& halted, Mailbox& mail) {
  try {
    const Scene scene = scene_from_json(parse_json_text(params, "run " + id));
    std::unique_ptr<SceneRunner> runner;
    if (!checkpoint.empty()) {
      try {
        runner = std::make_unique<SceneRunner>(scene, checkpoint);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "\npipeflow[rank %d]: warning: run %s: checkpoint unusable (%s); restarting it\n", rank,
                     id.c_str(), e.what());
      }
    }
    if (!runner) runner = std::make_unique<SceneRunner>(scene);
    auto last_ck = Clock::now(), last_progress = Clock::now();
    while (runner->advance()) {
      if (halted()) {
        wire::Writer w;
        w.str(id).i64(runner->engine().step_count()).bytes(runner->checkpoint());
        mail.post(kInterrupted, w.take());
        return;
      }
      if (since(last_ck) >= opt.checkpoint_every) {
        wire::Writer w;
        w.str(id).i64(runner->engine().step_count()).bytes(runner->checkpoint());
        mail.post(kCheckpoint, w.take());
        last_ck = Clock::now();
      }
      if (since(last_progress) >= 2.0) {
        wire::Writer w;
        w.str(id).f64(runner->progress());
        mail.post(kProgress, w.take());
        last_progress = Clock::now();
      }
    }
    wire::Writer w;
    w.str(id).results(results_of(*runner, scene));
    mail.post(kResult, w.take());
  } catch (const std::exception& e) {
    wire::Writer w;
    w.str(id).str(e.what());
    mail.post(kFailed, w.take());
  }
}

/// Runs engines for rank 0 until it says BYE; returns true if rank 0 reports that a rank died.
bool work(int rank, const SchedulerOptions& opt) {
  const int threads = opt.threads > 0 ? opt.threads
                                      : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  std::fprintf(stderr, "pipeflow[rank %d]: worker pid %d, %d engine%s\n", rank, static_cast<int>(getpid()), threads,
               threads == 1 ? "" : "s");
  // `threads` engine threads; the main thread only talks MPI (no slot reserved for it).
  tbb::global_control gc(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads) + 1);
  tbb::task_arena arena(threads, 0);
  Mailbox mail;
  Outbox out;
  std::atomic<int> engines{0};
  std::atomic<bool> stop{false};
  const std::function<bool()> halted = [&stop] { return stop.load() || stop_requested(); };
  bool asked = false, no_more = false, said_bye = false, a_rank_died = false;
  long runs = 0;
  auto last_sent = Clock::now();
  while (true) {
    for (auto& [tag, bytes] : mail.take()) {
      out.send(0, tag, std::move(bytes));
      last_sent = Clock::now();
    }
    if (!said_bye && since(last_sent) >= 1.0) {  // heartbeat: rank 0 takes a silent rank for dead
      out.send(0, kAlive);
      last_sent = Clock::now();
    }
    out.progress();
    if (stop_requested()) stop = true;
    if (stop) no_more = true;
    if (!asked && !no_more && engines.load() < threads) {
      out.send(0, kRequest);
      asked = true;
    }
    // Done: no engine running (checked first: an engine posts its last message, then ends) and
    // nothing left to send.
    if (!said_bye && no_more && !asked && engines.load() == 0 && mail.empty()) {
      out.send(0, kBye);
      said_bye = true;
    }
    Message m;
    if (!poll(0, m)) {
      nap();
      continue;
    }
    if (m.tag == kBye) {
      wire::Reader rd(m.bytes, "BYE from rank 0");
      a_rank_died = rd.i64() != 0;
      break;
    }
    if (m.tag == kNone) {
      asked = false;
      no_more = true;
    } else if (m.tag == kStop) {
      stop = true;
    } else if (m.tag == kRun) {
      asked = false;
      wire::Reader rd(m.bytes, "run from rank 0");
      std::string id = rd.str(), params = rd.str();
      wire::Bytes ck = rd.bytes();
      rd.expect_end();
      if (halted()) {  // arrived after STOP: give it back untouched
        wire::Writer w;
        w.str(id);
        out.send(0, kRelease, w.take());
        continue;
      }
      ++engines;
      ++runs;
      arena.enqueue([&, rank, id = std::move(id), params = std::move(params), ck = std::move(ck)] {
        run_engine(rank, id, params, ck, opt, halted, mail);
        --engines;
      });
    }
  }
  out.drain();
  std::fprintf(stderr, "pipeflow[rank %d]: %ld run%s handled\n", rank, runs, runs == 1 ? "" : "s");
  return a_rank_died;
}

}  // namespace

MpiOutcome run_campaign_mpi(const std::function<MpiTarget()>& prepare, const SchedulerOptions& opt) {
  MpiSession mpi;
  MpiOutcome outcome;
  if (mpi.rank() != 0) {
    if (work(mpi.rank(), opt)) mpi.skip_finalize();
    return outcome;
  }
  outcome.coordinator = true;
  const int workers = mpi.size() - 1;
  MpiTarget target;
  try {
    if (workers < 1)
      throw InputError({{"--mpi", std::to_string(mpi.size()) + " rank",
                         "needs at least 2 MPI ranks (rank 0 keeps the database, ranks 1..N-1 run engines): "
                         "mpirun -n N pipeflow ... --mpi with N >= 2"}});
    target = prepare();
  } catch (...) {
    coordinate(workers, nullptr, {}, "", opt);  // send the workers home, then report the error
    throw;
  }
  outcome.db_path = target.db_path;
  std::deque<db::RunInfo> queue;
  std::optional<db::Store> store;
  try {
    store.emplace(db::Store::open(target.db_path, false));
    store->requeue_running(target.campaign);  // we hold the lock: anything "running" is stale
    store->requeue_failed(opt.max_attempts, target.campaign);
    std::vector<db::RunInfo> todo = store->runs(target.campaign, db::kPending);
    if (opt.max_runs >= 0 && static_cast<long>(todo.size()) > opt.max_runs) todo.resize(static_cast<std::size_t>(opt.max_runs));
    queue.assign(todo.begin(), todo.end());
  } catch (...) {
    coordinate(workers, nullptr, {}, "", opt);
    throw;
  }
  std::fprintf(stderr, "pipeflow: %zu runs to do on %d MPI worker rank%s (rank 0 keeps the database %s)\n", queue.size(),
               workers, workers == 1 ? "" : "s", target.db_path.c_str());
  bool died = false;
  outcome.report = coordinate(workers, &*store, std::move(queue), target.db_path, opt, &died);
  if (died) {
    std::fprintf(stderr, "pipeflow: a worker rank died; the other ranks leave without MPI_Finalize (which would wait for it)\n");
    mpi.skip_finalize();
  }
  return outcome;
}

}  // namespace pipeflow
