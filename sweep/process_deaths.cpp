#include "sweep/process_deaths.hpp"

#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <sstream>

namespace pipeflow {
namespace {

constexpr int kFatalSignals[] = {SIGSEGV, SIGABRT, SIGBUS, SIGFPE, SIGILL};

std::atomic<int> g_lock_fd{-1};  // the held lock file, for the signal handler
bool g_held = false;             // the record below belongs to the held lock
LockRecord g_record;
thread_local char t_run[64] = {0};  // the run this thread drives, for the signal handler
struct sigaction g_previous[NSIG];

const char* signal_name(int sig) {
  switch (sig) {
    case SIGSEGV: return "SIGSEGV";
    case SIGABRT: return "SIGABRT";
    case SIGBUS: return "SIGBUS";
    case SIGFPE: return "SIGFPE";
    case SIGILL: return "SIGILL";
    case SIGKILL: return "SIGKILL";
    default: return "";
  }
}

// Only async-signal-safe calls from here to the end of on_fatal: no allocation, no stdio.
void put(char* buf, std::size_t& n, std::size_t cap, const char* s) {
  while (*s && n + 1 < cap) buf[n++] = *s++;
}
void put_int(char* buf, std::size_t& n, std::size_t cap, int v) {
  char digits[12];
  int k = 0;
  do digits[k++] = static_cast<char>('0' + v % 10); while ((v /= 10) > 0 && k < 11);
  while (k > 0 && n + 1 < cap) buf[n++] = digits[--k];
}

extern "C" void on_fatal(int sig) {
  const char* run = t_run[0] ? t_run : "-";
  char line[160];
  std::size_t n = 0;
  put(line, n, sizeof line, "crash ");
  put_int(line, n, sizeof line, sig);
  put(line, n, sizeof line, " ");
  put(line, n, sizeof line, run);
  put(line, n, sizeof line, "\n");
  const int fd = g_lock_fd.load();
  if (fd >= 0) {
    const off_t end = lseek(fd, 0, SEEK_END);
    if (end >= 0) {
      [[maybe_unused]] auto w = pwrite(fd, line, n, end);
    }
  }
  char say[200];
  std::size_t m = 0;
  put(say, m, sizeof say, "\npipeflow: fatal signal ");
  put_int(say, m, sizeof say, sig);
  put(say, m, sizeof say, " (");
  put(say, m, sizeof say, signal_name(sig));
  put(say, m, sizeof say, t_run[0] ? ") while run " : ") outside any run");
  put(say, m, sizeof say, t_run[0] ? t_run : "");
  put(say, m, sizeof say, t_run[0] ? " was running\n" : "\n");
  [[maybe_unused]] auto w = write(2, say, m);
  sigaction(sig, &g_previous[sig], nullptr);  // the previous handler (a sanitizer's) or the default
  raise(sig);
}

void install_fatal_handlers() {
  static std::once_flag once;
  std::call_once(once, [] {
    struct sigaction sa {};
    sa.sa_handler = on_fatal;
    sigemptyset(&sa.sa_mask);
    for (int sig : kFatalSignals) sigaction(sig, &sa, &g_previous[sig]);
  });
}

void write_record(int fd, const LockRecord& record) {
  const std::string text = format_lock_record(record);
  [[maybe_unused]] auto t = ftruncate(fd, 0);
  [[maybe_unused]] auto w = pwrite(fd, text.data(), text.size(), 0);
}

/// Counts of runs that are no longer running or pending (done, failed) are dropped.
void forget_final(const db::Store& store) {
  for (auto it = g_record.deaths.begin(); it != g_record.deaths.end();) {
    const auto info = store.run(it->first);
    if (!info || info->state == db::kDone || info->state == db::kFailed) it = g_record.deaths.erase(it);
    else ++it;
  }
}

}  // namespace

LockRecord parse_lock_record(const std::string& text) {
  LockRecord r;
  std::istringstream lines(text);
  std::string line;
  bool first = true;
  while (std::getline(lines, line)) {
    std::istringstream words(line);
    std::string kind;
    words >> kind;
    if (first && !kind.empty() && kind.find_first_not_of("0123456789") == std::string::npos) r.pid = kind;
    first = false;
    if (kind == "crash") {
      int sig = 0;
      std::string run;
      if (words >> sig >> run) {
        r.crash_signal = sig;
        r.crash_run = run == "-" ? "" : run;
      }
    } else if (kind == "deaths") {
      std::string run;
      DeathCount d;
      if (words >> run >> d.deaths >> d.step >> d.signal && d.deaths > 0) r.deaths[run] = d;
    }
  }
  return r;
}

std::string format_lock_record(const LockRecord& record) {
  std::string text = record.pid + "\n";
  for (const auto& [run, d] : record.deaths)
    text += "deaths " + run + " " + std::to_string(d.deaths) + " " + std::to_string(d.step) + " " +
            std::to_string(d.signal) + "\n";
  return text;
}

void hold_lock_record(int fd, LockRecord previous) {
  previous.pid = std::to_string(getpid());
  g_record = std::move(previous);
  g_held = true;
  // The crash record of the previous holder stays in memory until the queue is prepared; the
  // file gets this holder's pid and the counts now, so a crash of ours is appended to them.
  write_record(fd, g_record);
  g_lock_fd.store(fd);
}

void release_lock_record() {
  g_lock_fd.store(-1);
  g_held = false;
  g_record = LockRecord{};
}

std::string death_message(const DeathCount& d) {
  std::string last = "signal not recorded: SIGKILL, or a death outside this process's handlers";
  if (d.signal != 0) {
    last = "signal " + std::to_string(d.signal);
    if (*signal_name(d.signal)) last += std::string(", ") + signal_name(d.signal);
  }
  return "the process died " + std::to_string(d.deaths) + " times while this run was running (last: " + last + ")";
}

long count_deaths_and_requeue(RunLedger& ledger, const std::string& campaign, const SchedulerOptions& opt) {
  db::Store& store = ledger.store();
  if (!g_held) {
    store.requeue_running(campaign);
    return 0;
  }
  long failed = 0;
  for (const db::RunInfo& r : store.runs(campaign, db::kRunning)) {
    const bool crashed = g_record.crash_signal != 0 && g_record.crash_run == r.run_id;
    if (!g_record.crash_run.empty() && !crashed) continue;  // its process crashed in another run
    const auto checkpoint = store.latest_checkpoint(r.run_id);
    const std::int64_t step = checkpoint ? checkpoint->step : -1;
    DeathCount& d = g_record.deaths[r.run_id];
    // Without a record naming the run that crashed, a death counts against a run in flight only
    // if it got no further than at its previous death: one that saved a checkpoint since was
    // moving (a kill from outside), and its count starts again.
    d.deaths = crashed || (d.deaths > 0 && step <= d.step) ? d.deaths + 1 : 1;
    d.step = step;
    d.signal = g_record.crash_signal;
    if (d.deaths < opt.death_limit) continue;
    ledger.give_up(r.run_id, death_message(d), opt.max_attempts);
    ++failed;
  }
  store.requeue_running(campaign);
  // The results file first: killed before the lock file is rewritten, this death is forgotten
  // (one more retry), never counted twice.
  forget_final(store);
  g_record.crash_signal = 0;
  g_record.crash_run.clear();
  if (const int fd = g_lock_fd.load(); fd >= 0) write_record(fd, g_record);
  return failed;
}

CurrentRun::CurrentRun(const std::string& run_id) {
  install_fatal_handlers();
  std::strncpy(t_run, run_id.c_str(), sizeof t_run - 1);
  t_run[sizeof t_run - 1] = 0;
}

CurrentRun::~CurrentRun() { t_run[0] = 0; }

void crash_if_asked(const std::string& run_id) {
  const char* asked = std::getenv("PIPEFLOW_FAULT_CRASH_RUN");
  if (asked == nullptr || *asked == 0) return;
  const std::string spec = asked;
  const auto colon = spec.find(':');
  if (spec.substr(0, colon) != run_id) return;
  const std::string how = colon == std::string::npos ? "SEGV" : spec.substr(colon + 1);
  std::fprintf(stderr, "\npipeflow: PIPEFLOW_FAULT_CRASH_RUN: run %s kills its process with SIG%s\n", run_id.c_str(),
               how.c_str());
  std::fflush(stderr);
  if (how == "ABRT") std::abort();
  if (how == "KILL") raise(SIGKILL);
  raise(SIGSEGV);
}

}  // namespace pipeflow
