// The MPI mode (see mpi_campaign.hpp). Only the main thread of each rank calls MPI
// (MPI_THREAD_FUNNELED); every send is non-blocking (MPI_Isend, buffers kept until MPI_Test says
// done) and every receive is polled (MPI_Iprobe), so two ranks sending large messages (a run with
// its checkpoint, a checkpoint back) to each other cannot deadlock.
//
// Protocol (tags below; payloads encoded with sweep/wire.hpp):
//   worker -> 0  REQUEST                      whenever it has an idle engine slot and may ask
//                ALIVE                        heartbeat, after 1 s with nothing else sent (rank 0
//                                             takes a rank silent for --worker-timeout for dead)
//   0 -> worker  RUN(id, params, checkpoint)  the run is claimed (RunLedger::claim: running)
//                NONE                         nothing left (or stopping): ask no more
//                STOP                         Ctrl-C / database error on rank 0: checkpoint and stop
//   worker -> 0  CHECKPOINT(id, step, blob)   RunLedger::checkpoint
//                PROGRESS(id, fraction)       RunLedger::progress
//                RESULT(id, results)          RunLedger::save (one transaction: results + done)
//                FAILED(id, error)            RunLedger::record_failure (retried by a later run/resume)
//                INTERRUPTED(id, step, blob)  RunLedger::interrupt (checkpoint + back to pending, one transaction)
//                RELEASE(id)                  a RUN that arrived after STOP: RunLedger::release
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
#include "sweep/campaign_rounds.hpp"
#include "sweep/run_driver.hpp"
#include "sweep/run_ledger.hpp"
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
/// Rank 0: serves the workers until every one has said BYE (or is taken for dead), hands out the
/// queue (claiming each run in the ledger) and writes what comes back through it. With ledger ==
/// nullptr (rank 0 could not prepare) it only sends the workers home.
///
/// A request is answered with RUN when a run is queued, with NONE once nothing is queued and no
/// run is out (or when stopping); until then it waits, because a run out on a worker that dies
/// comes back to the queue. A worker silent for opt.worker_timeout seconds (workers send a
/// heartbeat every second) is taken for dead: its runs go back to pending and to the queue, and
/// are handed out again from their last checkpoints. This needs the MPI launcher to keep the job
/// alive when a rank dies (Open MPI: mpirun --enable-recovery); otherwise the launcher ends the
/// job and `resume` continues it (docs/cluster.md).
///
/// Once the queue is empty and no run is out, the next round of the campaign's refinement or
/// replicates is registered and queued, decided from the results written so far
/// (sweep/campaign_rounds.hpp), as the local loop does between its pools.
class Coordinator {
 public:
  Coordinator(int workers, RunLedger* ledger, std::deque<QueuedRun> queue, const std::string& campaign,
              const SchedulerOptions& opt)
      : workers_(workers), ledger_(ledger), before_(ledger ? ledger->report() : SchedulerReport{}),
        queue_(std::move(queue)), campaign_(campaign), opt_(opt), total_(static_cast<long>(queue_.size())),
        active_(workers), ranks_(static_cast<std::size_t>(workers) + 1) {}

  /// Until every worker is gone; then BYE to those that said BYE. True if a rank died.
  bool serve() {
    const auto t_start = Clock::now();
    auto last_log = Clock::now();
    while (active_ > 0) {
      out_.progress();
      if (halted() && !stop_sent_) send_stop_to_all();
      answer_waiting();
      if (since(last_log) >= opt_.log_every && total_ > 0) {
        last_log = Clock::now();
        const SchedulerReport now = ledger_->report();  // the runs handed out: the tally since serving began
        std::fprintf(stderr, "pipeflow: done %ld/%ld, out on workers %zu, failed %ld, %s elapsed\n",
                     now.done - before_.done, total_, out_on_.size(), now.failed - before_.failed,
                     eta_text(since(t_start)).c_str());
      }
      Message m;
      if (poll(MPI_ANY_SOURCE, m)) {
        receive(m);
        continue;
      }
      // Only with nothing left to read (a busy rank 0 has not missed anyone's heartbeat).
      for (int w = 1; w <= workers_; ++w)
        if (!rank(w).gone && since(rank(w).heard) > opt_.worker_timeout) take_for_dead(w);
      nap();
    }
    if (ledger_ && !queue_.empty() && !halted()) {  // every worker died: the rest waits for `resume`
      std::fprintf(stderr, "\npipeflow: error: no worker rank left; %zu runs stay pending\n", queue_.size());
      ledger_->count(&SchedulerReport::interrupted, static_cast<long>(queue_.size()));
    }
    for (int w : said_bye_) out_.send(w, kBye, wire::Writer().i64(died_ ? 1 : 0).take());  // 1: skip MPI_Finalize
    out_.drain();
    return died_;
  }

 private:
  struct Rank {
    bool gone = false, dead = false, told_to_stop = false;  // said BYE / taken for dead
    Clock::time_point heard = Clock::now();
  };
  Rank& rank(int w) { return ranks_[static_cast<std::size_t>(w)]; }
  /// Stopping: Ctrl-C, a results file that failed (the ledger is broken), a garbled message.
  bool halted() const { return stop_requested() || garbled_ || (ledger_ && ledger_->broken()); }

  void send_stop_to_all() {
    for (int w = 1; w <= workers_; ++w)  // a worker whose BYE is on its way drops it (it waits for ours)
      if (!rank(w).gone) out_.send(w, kStop);
    stop_sent_ = true;
  }

  /// Sends `worker` the next run of the queue; false if the queue has none.
  bool hand_out(int worker) {
    while (ledger_ && !halted() && !queue_.empty()) {
      QueuedRun q = std::move(queue_.front());
      queue_.pop_front();
      const std::string id = q.info.run_id;
      try {
        const std::optional<ClaimedRun> claimed = ledger_->claim(id);
        if (!claimed) continue;  // another process had it
        const auto& ck = claimed->checkpoint;
        if (ck)  // one line per run handed out: which rank has it (for the cluster log)
          std::fprintf(stderr, "pipeflow: run %s resumes from its checkpoint at step %lld on rank %d\n", id.c_str(),
                       static_cast<long long>(ck->step), worker);
        else
          std::fprintf(stderr, "pipeflow: run %s starts on rank %d\n", id.c_str(), worker);
        wire::Writer w;
        // The results file's path too: a run whose scene asks for snapshots writes them beside it.
        w.str(id).str(q.info.params_json).bytes(ck ? ck->blob : wire::Bytes{}).str(ledger_->db_path());
        out_.send(worker, kRun, w.take());
        out_on_.emplace(id, std::make_pair(worker, std::move(q)));
        return true;
      } catch (const db::StoreError& e) {
        ledger_->store_failed(id, "claiming it", e);
      }
    }
    return false;
  }

  void answer_waiting() {
    while (!waiting_.empty()) {
      if (!halted() && hand_out(waiting_.front())) {
        waiting_.pop_front();
        continue;
      }
      if (!halted() && !out_on_.empty()) return;  // a run out may come back; let them wait
      if (!halted() && queue_.empty() && next_round()) continue;
      for (int w : waiting_) out_.send(w, kNone);
      waiting_.clear();
    }
  }

  /// Queues the next round of refinement or replicates; false when there is none (or a write
  /// failed: the next session decides it again from the same results).
  bool next_round() {
    if (!ledger_) return false;
    try {
      const std::optional<SchedulerOptions> o = begin_next_round(*ledger_, campaign_, opt_);
      if (!o) return false;
      std::vector<QueuedRun> more = prepare_queue(*ledger_, campaign_, *o);
      if (more.empty()) return false;
      std::fprintf(stderr, "pipeflow: %zu more runs: the next round (refinement or replicates)\n", more.size());
      total_ += static_cast<long>(more.size());
      queue_.assign(std::make_move_iterator(more.begin()), std::make_move_iterator(more.end()));
      return true;
    } catch (const db::StoreError& e) {
      ledger_->store_failed("(next round)", "registering it", e);
      ledger_->count(&SchedulerReport::unsaved);
      return false;
    }
  }

  void take_for_dead(int w) {
    rank(w).dead = rank(w).gone = true;
    died_ = true;
    --active_;
    out_.abandon(w);
    waiting_.erase(std::remove(waiting_.begin(), waiting_.end(), w), waiting_.end());
    std::string ids;
    for (auto it = out_on_.begin(); it != out_on_.end();) {
      if (it->second.first != w) {
        ++it;
        continue;
      }
      ids += " " + it->first;
      try {
        ledger_->release(it->first);  // back to pending, the attempt given back
      } catch (const db::StoreError& e) {
        ledger_->store_failed(it->first, "releasing it", e);
      }
      queue_.push_front(std::move(it->second.second));
      it = out_on_.erase(it);
    }
    std::fprintf(stderr,
                 "\npipeflow: error: rank %d silent for %.0f s: taken for dead; its runs go to other ranks from "
                 "their last checkpoints:%s\n",
                 w, opt_.worker_timeout, ids.empty() ? " (none)" : ids.c_str());
  }

  /// A message from a rank taken for dead: it was not dead after all. Stop it and ignore its
  /// results (its runs went elsewhere).
  void from_the_dead(const Message& m) {
    Rank& r = rank(m.source);
    if (!r.told_to_stop) out_.send(m.source, kStop);
    r.told_to_stop = true;
    if (m.tag == kRequest) out_.send(m.source, kNone);
    if (m.tag == kBye) out_.send(m.source, kBye, wire::Writer().i64(1).take());
  }

  void receive(const Message& m) {
    rank(m.source).heard = Clock::now();
    if (rank(m.source).dead) return from_the_dead(m);
    wire::Reader rd(m.bytes, "message from rank " + std::to_string(m.source));
    std::string id;
    try {
      switch (m.tag) {
        case kAlive: break;
        case kRequest: waiting_.push_back(m.source); break;
        case kCheckpoint: on_checkpoint(rd, id); break;
        case kProgress: on_progress(rd, id); break;
        case kResult: on_result(rd, id); break;
        case kFailed: on_failed(rd, id, m.source); break;
        case kInterrupted: on_interrupted(rd, id); break;
        case kRelease: on_release(rd, id); break;
        case kBye: on_bye(m.source); break;
        default:
          throw std::runtime_error("unknown message tag " + std::to_string(m.tag) + " from rank " + std::to_string(m.source));
      }
    } catch (const db::StoreError& e) {
      // The results database failed, not the run: stop everything (as the local scheduler).
      ledger_->store_failed(id, "writing its state", e);
    } catch (const std::runtime_error& e) {
      // A malformed message: a bug or a mismatched binary on another node. Stop cleanly.
      std::fprintf(stderr, "\npipeflow: error: %s; stopping all runs\n", e.what());
      garbled_ = true;
    }
  }

  // Each handler reads its message whole, then takes the run off the list of runs out and writes
  // through the ledger.
  void on_checkpoint(wire::Reader& rd, std::string& id) {
    id = rd.str();
    const std::int64_t step = rd.i64();
    const wire::Bytes blob = rd.bytes();
    rd.expect_end();
    ledger_->checkpoint(id, step, blob);
  }
  void on_progress(wire::Reader& rd, std::string& id) {
    id = rd.str();
    ledger_->progress(id, rd.f64());
  }
  void on_result(wire::Reader& rd, std::string& id) {
    id = rd.str();
    const db::RunResults res = rd.results();
    rd.expect_end();
    out_on_.erase(id);
    ledger_->save(id, res);
  }
  void on_failed(wire::Reader& rd, std::string& id, int source) {
    id = rd.str();
    const std::string what = rd.str();
    out_on_.erase(id);
    ledger_->record_failure(id, what, "rank " + std::to_string(source));
  }
  void on_interrupted(wire::Reader& rd, std::string& id) {
    id = rd.str();
    const std::int64_t step = rd.i64();
    const wire::Bytes blob = rd.bytes();
    rd.expect_end();
    out_on_.erase(id);
    ledger_->interrupt(id, step, blob);
  }
  void on_release(wire::Reader& rd, std::string& id) {
    id = rd.str();
    out_on_.erase(id);
    ledger_->release(id);
  }
  void on_bye(int source) {
    rank(source).gone = true;
    said_bye_.push_back(source);
    --active_;
  }

  const int workers_;
  RunLedger* ledger_;
  const SchedulerReport before_;  ///< the ledger's tally when serving began (the queue's own failures)
  std::deque<QueuedRun> queue_;
  const std::string campaign_;
  const SchedulerOptions& opt_;
  long total_;
  int active_;
  std::vector<Rank> ranks_;
  std::map<std::string, std::pair<int, QueuedRun>> out_on_;  // runs handed out: run id -> (rank, run)
  std::deque<int> waiting_;                                  // ranks whose request is not answered yet
  std::vector<int> said_bye_;  // acknowledged at the end, when it is known whether a rank died
  Outbox out_;
  bool died_ = false, stop_sent_ = false, garbled_ = false;
};

/// Sends every worker home (rank 0 could not prepare the campaign).
void send_workers_home(int workers, const SchedulerOptions& opt) { Coordinator(workers, nullptr, {}, "", opt).serve(); }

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

/// The worker's sink: checkpoints and progress go to rank 0 through the mailbox.
class MailboxSink : public RunSink {
 public:
  MailboxSink(Mailbox& mail, const std::string& id, std::function<int()> threads)
      : mail_(mail), id_(id), threads_(std::move(threads)) {}
  int threads() override { return threads_(); }
  void checkpoint(std::int64_t step, std::vector<std::uint8_t> blob) override {
    wire::Writer w;
    w.str(id_).i64(step).bytes(blob);
    mail_.post(kCheckpoint, w.take());
  }
  void progress(double fraction) override {
    wire::Writer w;
    w.str(id_).f64(fraction);
    mail_.post(kProgress, w.take());
  }

 private:
  Mailbox& mail_;
  const std::string& id_;
  std::function<int()> threads_;
};

/// One run on an engine thread, from its checkpoint if it has one; everything goes to `mail`.
void run_engine(int rank, const std::string& id, const std::string& params, const wire::Bytes& checkpoint,
                const SchedulerOptions& opt, const std::function<bool()>& halted, Mailbox& mail,
                const std::function<int()>& threads) {
  try {
    const Scene scene = scene_from_json(parse_json_text(params, "run " + id));
    MailboxSink sink(mail, id, threads);
    const RunEnd end = drive_run(id, scene, checkpoint, opt, halted, sink, "pipeflow[rank " + std::to_string(rank) + "]");
    wire::Writer w;
    if (end.finished) {
      w.str(id).results(end.results);
      mail.post(kResult, w.take());
    } else {
      w.str(id).i64(end.step).bytes(end.checkpoint);
      mail.post(kInterrupted, w.take());
    }
  } catch (const std::exception& e) {
    wire::Writer w;
    w.str(id).str(e.what());
    mail.post(kFailed, w.take());
  }
}

/// A worker rank: runs engines for rank 0 until it says BYE. Its main thread only talks MPI, in
/// one loop of named steps: forward what the engines posted, ask for a run while an engine slot
/// is idle, say BYE once nothing is left, and act on what rank 0 sent. The conversation with rank
/// 0 is a small state machine (Talk); the engines see only `stop_` and `none_left_`.
class Worker {
 public:
  Worker(int rank, const SchedulerOptions& opt)
      : rank_(rank), opt_(opt), threads_(engine_threads(opt)),
        // `threads` engine threads; the main thread only talks MPI (no slot reserved for it).
        gc_(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads_) + 1),
        arena_(threads_, 0) {}

  /// Until rank 0's BYE; true if rank 0 reports that a rank died.
  bool run() {
    std::fprintf(stderr, "pipeflow[rank %d]: worker pid %d, %d engine%s\n", rank_, static_cast<int>(getpid()), threads_,
                 threads_ == 1 ? "" : "s");
    bool a_rank_died = false;
    while (true) {
      forward_mail();
      if (stop_requested()) stop_ = true;
      if (stop_) stop_asking();
      ask_if_idle();
      if (asked() && since(asked_at_) >= kStarvedAfter) none_left_ = true;
      say_bye_when_done();
      Message m;
      if (!poll(0, m)) {
        nap();
        continue;
      }
      if (m.tag == kBye) {
        a_rank_died = wire::Reader(m.bytes, "BYE from rank 0").i64() != 0;
        break;
      }
      act_on(m);
    }
    out_.drain();
    std::fprintf(stderr, "pipeflow[rank %d]: %ld run%s handled\n", rank_, runs_, runs_ == 1 ? "" : "s");
    return a_rank_died;
  }

 private:
  /// Where the conversation with rank 0 is.
  enum class Talk {
    kMayAsk,     ///< no request open; one is sent when an engine slot is idle
    kAsked,      ///< a request open
    kAskedLast,  ///< a request open, and stopping: its answer is the last
    kNoMore,     ///< no more requests (NONE, or stopping); the engines finish
    kSaidBye,    ///< BYE sent; waiting for rank 0's
  };
  bool asked() const { return talk_ == Talk::kAsked || talk_ == Talk::kAskedLast; }

  // Threads inside the runs: one each while rank 0 has runs for this rank, then the rank's engine
  // threads shared among its running runs (threads_per_run). Rank 0 answers NONE only once no run
  // is out anywhere (a refinement round may still come), so "no more runs" is also a request left
  // unanswered for kStarvedAfter: nothing is queued now. A run arriving later takes the share back.
  static constexpr double kStarvedAfter = 1.0;  // [s]; rank 0 answers a request within milliseconds
  int share() const { return threads_per_run(threads_, engines_.load(), !none_left_.load()); }
  bool halted() const { return stop_.load() || stop_requested(); }

  /// What the engines posted goes to rank 0; after 1 s with nothing sent, a heartbeat (rank 0
  /// takes a silent rank for dead).
  void forward_mail() {
    for (auto& [tag, bytes] : mail_.take()) {
      out_.send(0, tag, std::move(bytes));
      last_sent_ = Clock::now();
    }
    if (talk_ != Talk::kSaidBye && since(last_sent_) >= 1.0) {
      out_.send(0, kAlive);
      last_sent_ = Clock::now();
    }
    out_.progress();
  }

  void stop_asking() {
    if (talk_ == Talk::kMayAsk) talk_ = Talk::kNoMore;
    if (talk_ == Talk::kAsked) talk_ = Talk::kAskedLast;
  }

  void ask_if_idle() {
    if (talk_ != Talk::kMayAsk || engines_.load() >= threads_) return;
    out_.send(0, kRequest);
    talk_ = Talk::kAsked;
    asked_at_ = Clock::now();
  }

  /// Done: no engine running (checked first: an engine posts its last message, then ends) and
  /// nothing left to send.
  void say_bye_when_done() {
    if (talk_ != Talk::kNoMore || engines_.load() != 0 || !mail_.empty()) return;
    out_.send(0, kBye);
    talk_ = Talk::kSaidBye;
  }

  void act_on(const Message& m) {
    if (m.tag == kNone) {
      if (talk_ != Talk::kSaidBye) talk_ = Talk::kNoMore;
      none_left_ = true;
    } else if (m.tag == kStop) {
      stop_ = true;
    } else if (m.tag == kRun) {
      if (talk_ == Talk::kAsked) talk_ = Talk::kMayAsk;
      if (talk_ == Talk::kAskedLast) talk_ = Talk::kNoMore;
      none_left_ = false;
      start_run(m);
    }
  }

  /// A run from rank 0 onto an engine thread; one that arrives after STOP goes back untouched.
  void start_run(const Message& m) {
    wire::Reader rd(m.bytes, "run from rank 0");
    std::string id = rd.str(), params = rd.str();
    wire::Bytes ck = rd.bytes();
    SchedulerOptions run_opt = opt_;
    run_opt.snapshot_db = rd.str();
    rd.expect_end();
    if (halted()) {
      wire::Writer w;
      w.str(id);
      out_.send(0, kRelease, w.take());
      return;
    }
    ++engines_;
    ++runs_;
    arena_.enqueue([this, id = std::move(id), params = std::move(params), ck = std::move(ck), run_opt] {
      run_engine(rank_, id, params, ck, run_opt, [this] { return halted(); }, mail_, [this] { return share(); });
      --engines_;
    });
  }

  const int rank_;
  const SchedulerOptions& opt_;
  const int threads_;
  tbb::global_control gc_;
  tbb::task_arena arena_;
  Mailbox mail_;
  Outbox out_;
  std::atomic<int> engines_{0};
  std::atomic<bool> stop_{false};
  std::atomic<bool> none_left_{false};
  Talk talk_ = Talk::kMayAsk;
  Clock::time_point asked_at_ = Clock::now();
  Clock::time_point last_sent_ = Clock::now();
  long runs_ = 0;
};

/// Runs engines for rank 0 until it says BYE; returns true if rank 0 reports that a rank died.
bool work(int rank, const SchedulerOptions& opt) { return Worker(rank, opt).run(); }

}  // namespace

MpiOutcome run_campaign_mpi(const std::function<SessionTarget()>& prepare, const SchedulerOptions& opt) {
  MpiSession mpi;
  MpiOutcome outcome;
  if (mpi.rank() != 0) {
    if (work(mpi.rank(), opt)) mpi.skip_finalize();
    return outcome;
  }
  outcome.coordinator = true;
  const int workers = mpi.size() - 1;
  SessionTarget target;
  std::optional<db::Store> store;
  std::optional<RunLedger> ledger;
  std::deque<QueuedRun> queue;
  try {
    if (workers < 1)
      throw InputError({{"--mpi", std::to_string(mpi.size()) + " rank",
                         "needs at least 2 MPI ranks (rank 0 keeps the database, ranks 1..N-1 run engines): "
                         "mpirun -n N pipeflow ... --mpi with N >= 2"}});
    target = prepare();
    store.emplace(db::Store::open(target.db_path));
    ledger.emplace(*store, target.db_path);
    std::vector<QueuedRun> todo = prepare_queue(*ledger, target.campaign, opt);
    queue.assign(std::make_move_iterator(todo.begin()), std::make_move_iterator(todo.end()));
  } catch (...) {
    send_workers_home(workers, opt);  // then report the error
    throw;
  }
  outcome.db_path = target.db_path;
  std::fprintf(stderr, "pipeflow: %zu runs to do on %d MPI worker rank%s (rank 0 keeps the database %s)\n", queue.size(),
               workers, workers == 1 ? "" : "s", target.db_path.c_str());
  const bool died = Coordinator(workers, &*ledger, std::move(queue), target.campaign, opt).serve();
  outcome.report = ledger->report();
  if (died) {
    std::fprintf(stderr, "pipeflow: a worker rank died; the other ranks leave without MPI_Finalize (which would wait for it)\n");
    mpi.skip_finalize();
  }
  return outcome;
}

}  // namespace pipeflow
