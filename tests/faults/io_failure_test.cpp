// Fail every write once (docs/faults.md §5). A test VFS, a thin
// wrapper over SQLite's default VFS registered as the process's default, fails the Nth xWrite,
// xSync or xTruncate (counted together over every file SQLite opens: the database, its WAL, a
// rollback journal, temporary files) with an I/O error (SQLITE_IOERR_WRITE / _FSYNC / _TRUNCATE),
// or, in the other variant, with SQLITE_FULL after writing half of the bytes (a disk that fills up
// mid-write). Each N runs in its own forked process, so a crash or a hang is one failed N:
//
//   campaign:   a 3-run campaign as `pipeflow run` does it (Store::open with create,
//               register_campaign, RunLock, run_campaign on 1 thread with checkpoint_every = 0, so
//               that every sample is checkpointed; the derived results are written by finish).
//               First the writes W of an uninterrupted session are counted; then for each N in
//               1..W: a fresh file, write N fails, the session must end by a StoreError or the
//               scheduler's "results database error" message (or complete when SQLite itself
//               absorbs the failure, as in its automatic WAL checkpoint); the file must then be
//               intact (integrity_check, no run failed, a done run has exactly the reference's
//               results, a run not done has none); the fault is turned off and the session resumed
//               (`pipeflow resume`: run_campaign; or `pipeflow run` again if registration failed);
//               the file must then equal the uninterrupted one in every run's state, scalars,
//               series and maps (wall times and timestamps left out), and no run may have been
//               finished twice (a test-only trigger logs every update to done).
//   checkpoint: one save_checkpoint (and the close of the store) on an existing file with two
//               checkpoints: afterwards the file holds the checkpoints from before or from after,
//               exactly as the call reported; a retry gives the state after.
//   merge:      one merge_from of a shard into an existing file (and the close): the same.
//
// The single operations are swept over every N. The campaign's W is larger: by default (ctest) its
// first and last kEdge writes and every kStride-th in between (the two variants at offset strides);
// PIPEFLOW_IO_SWEEP=full takes every N, PIPEFLOW_IO_SWEEP=K every K-th (of every case),
// PIPEFLOW_IO_SWEEP=n:17,230 just those. The summary lines ("io sweep ...") give W, the outcomes and
// the time; PIPEFLOW_IO_KEEP=1 keeps the files (and the last case's stderr) in /tmp/pf-iofault-*.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "db/store.hpp"
#include "sweep/scheduler.hpp"
#include "sweep/spec.hpp"

namespace pipeflow {
namespace {

namespace fs = std::filesystem;

// ============================================================================ the fault VFS

enum Op { kWrite = 0, kSync = 1, kTruncate = 2 };
enum Kind { kMainDb = 0, kWal = 1, kJournal = 2, kTemp = 3, kOther = 4 };
const char* const kOpNames[] = {"xWrite", "xSync", "xTruncate"};
const char* const kKindNames[] = {"database", "WAL", "journal", "temp", "other"};

struct FaultState {
  std::atomic<bool> counting{false};
  std::atomic<long> seen{0};     // writes + syncs + truncates while counting
  std::atomic<long> fail_at{0};  // 0: never
  std::atomic<int> code{SQLITE_IOERR};
  std::atomic<bool> fired{false};
  std::atomic<int> fired_op{-1}, fired_kind{-1};
  std::atomic<long long> fired_offset{-1};
  std::atomic<long> by[5][3] = {};
};
FaultState g_fault;

struct ShimFile {
  sqlite3_file base;
  sqlite3_file* real;
  int kind;
};
constexpr std::size_t kShimHeader = (sizeof(ShimFile) + 15) / 16 * 16;

sqlite3_vfs* g_real_vfs = nullptr;
sqlite3_vfs g_shim_vfs;
sqlite3_io_methods g_methods[4];  // by the real file's iVersion (1..3)

sqlite3_file* real_of(sqlite3_file* f) { return reinterpret_cast<ShimFile*>(f)->real; }

/// Counts one write/sync/truncate; the fail_at-th returns the error.
int inject(sqlite3_file* f, Op op, long long offset) {
  if (!g_fault.counting.load()) return SQLITE_OK;
  const int kind = reinterpret_cast<ShimFile*>(f)->kind;
  const long n = ++g_fault.seen;
  ++g_fault.by[kind][op];
  if (n != g_fault.fail_at.load()) return SQLITE_OK;
  g_fault.fired = true;
  g_fault.fired_op = op;
  g_fault.fired_kind = kind;
  g_fault.fired_offset = offset;
  if (g_fault.code.load() == SQLITE_FULL) return SQLITE_FULL;
  return op == kWrite ? SQLITE_IOERR_WRITE : op == kSync ? SQLITE_IOERR_FSYNC : SQLITE_IOERR_TRUNCATE;
}

int x_close(sqlite3_file* f) { return real_of(f)->pMethods->xClose(real_of(f)); }
int x_read(sqlite3_file* f, void* b, int n, sqlite3_int64 off) { return real_of(f)->pMethods->xRead(real_of(f), b, n, off); }
int x_write(sqlite3_file* f, const void* b, int n, sqlite3_int64 off) {
  if (const int rc = inject(f, kWrite, off)) {
    // A full disk: the first half of the bytes reach the file, as a short write(2) would leave them.
    if (rc == SQLITE_FULL && n > 1) real_of(f)->pMethods->xWrite(real_of(f), b, n / 2, off);
    return rc;
  }
  return real_of(f)->pMethods->xWrite(real_of(f), b, n, off);
}
int x_truncate(sqlite3_file* f, sqlite3_int64 size) {
  if (const int rc = inject(f, kTruncate, size)) return rc;
  return real_of(f)->pMethods->xTruncate(real_of(f), size);
}
int x_sync(sqlite3_file* f, int flags) {
  if (const int rc = inject(f, kSync, -1)) return rc;
  return real_of(f)->pMethods->xSync(real_of(f), flags);
}
int x_file_size(sqlite3_file* f, sqlite3_int64* s) { return real_of(f)->pMethods->xFileSize(real_of(f), s); }
int x_lock(sqlite3_file* f, int l) { return real_of(f)->pMethods->xLock(real_of(f), l); }
int x_unlock(sqlite3_file* f, int l) { return real_of(f)->pMethods->xUnlock(real_of(f), l); }
int x_check_reserved(sqlite3_file* f, int* r) { return real_of(f)->pMethods->xCheckReservedLock(real_of(f), r); }
int x_file_control(sqlite3_file* f, int op, void* a) { return real_of(f)->pMethods->xFileControl(real_of(f), op, a); }
int x_sector_size(sqlite3_file* f) { return real_of(f)->pMethods->xSectorSize(real_of(f)); }
int x_device(sqlite3_file* f) { return real_of(f)->pMethods->xDeviceCharacteristics(real_of(f)); }
int x_shm_map(sqlite3_file* f, int pg, int sz, int ext, void volatile** p) {
  return real_of(f)->pMethods->xShmMap(real_of(f), pg, sz, ext, p);
}
int x_shm_lock(sqlite3_file* f, int o, int n, int fl) { return real_of(f)->pMethods->xShmLock(real_of(f), o, n, fl); }
void x_shm_barrier(sqlite3_file* f) { real_of(f)->pMethods->xShmBarrier(real_of(f)); }
int x_shm_unmap(sqlite3_file* f, int d) { return real_of(f)->pMethods->xShmUnmap(real_of(f), d); }
int x_fetch(sqlite3_file* f, sqlite3_int64 off, int n, void** p) { return real_of(f)->pMethods->xFetch(real_of(f), off, n, p); }
int x_unfetch(sqlite3_file* f, sqlite3_int64 off, void* p) { return real_of(f)->pMethods->xUnfetch(real_of(f), off, p); }

int kind_of(int flags) {
  if (flags & SQLITE_OPEN_MAIN_DB) return kMainDb;
  if (flags & SQLITE_OPEN_WAL) return kWal;
  if (flags & (SQLITE_OPEN_MAIN_JOURNAL | SQLITE_OPEN_SUPER_JOURNAL)) return kJournal;
  if (flags & (SQLITE_OPEN_TEMP_DB | SQLITE_OPEN_TEMP_JOURNAL | SQLITE_OPEN_TRANSIENT_DB | SQLITE_OPEN_SUBJOURNAL))
    return kTemp;
  return kOther;
}

int x_open(sqlite3_vfs*, sqlite3_filename name, sqlite3_file* file, int flags, int* out_flags) {
  auto* shim = reinterpret_cast<ShimFile*>(file);
  shim->real = reinterpret_cast<sqlite3_file*>(reinterpret_cast<char*>(file) + kShimHeader);
  shim->kind = kind_of(flags);
  shim->base.pMethods = nullptr;
  const int rc = g_real_vfs->xOpen(g_real_vfs, name, shim->real, flags, out_flags);
  // SQLite calls xClose whenever pMethods is set, even if the open failed: mirror the real file.
  if (shim->real->pMethods) shim->base.pMethods = &g_methods[std::min(3, shim->real->pMethods->iVersion)];
  return rc;
}
int v_delete(sqlite3_vfs*, const char* n, int d) { return g_real_vfs->xDelete(g_real_vfs, n, d); }
int v_access(sqlite3_vfs*, const char* n, int f, int* r) { return g_real_vfs->xAccess(g_real_vfs, n, f, r); }
int v_full(sqlite3_vfs*, const char* n, int k, char* o) { return g_real_vfs->xFullPathname(g_real_vfs, n, k, o); }
void* v_dlopen(sqlite3_vfs*, const char* n) { return g_real_vfs->xDlOpen(g_real_vfs, n); }
void v_dlerror(sqlite3_vfs*, int k, char* m) { g_real_vfs->xDlError(g_real_vfs, k, m); }
void (*v_dlsym(sqlite3_vfs*, void* h, const char* s))(void) { return g_real_vfs->xDlSym(g_real_vfs, h, s); }
void v_dlclose(sqlite3_vfs*, void* h) { g_real_vfs->xDlClose(g_real_vfs, h); }
int v_random(sqlite3_vfs*, int n, char* o) { return g_real_vfs->xRandomness(g_real_vfs, n, o); }
int v_sleep(sqlite3_vfs*, int us) { return g_real_vfs->xSleep(g_real_vfs, us); }
int v_time(sqlite3_vfs*, double* t) { return g_real_vfs->xCurrentTime(g_real_vfs, t); }
int v_last_error(sqlite3_vfs*, int n, char* m) { return g_real_vfs->xGetLastError(g_real_vfs, n, m); }
int v_time64(sqlite3_vfs*, sqlite3_int64* t) { return g_real_vfs->xCurrentTimeInt64(g_real_vfs, t); }

/// Registers the shim as the default VFS of this process (once).
void install_fault_vfs() {
  if (g_real_vfs) return;
  g_real_vfs = sqlite3_vfs_find(nullptr);
  if (!g_real_vfs) throw std::runtime_error("no default SQLite VFS");
  for (int v = 1; v <= 3; ++v) {
    sqlite3_io_methods& m = g_methods[v];
    m = sqlite3_io_methods{};
    m.iVersion = v;
    m.xClose = x_close;
    m.xRead = x_read;
    m.xWrite = x_write;
    m.xTruncate = x_truncate;
    m.xSync = x_sync;
    m.xFileSize = x_file_size;
    m.xLock = x_lock;
    m.xUnlock = x_unlock;
    m.xCheckReservedLock = x_check_reserved;
    m.xFileControl = x_file_control;
    m.xSectorSize = x_sector_size;
    m.xDeviceCharacteristics = x_device;
    if (v >= 2) {
      m.xShmMap = x_shm_map;
      m.xShmLock = x_shm_lock;
      m.xShmBarrier = x_shm_barrier;
      m.xShmUnmap = x_shm_unmap;
    }
    if (v >= 3) {
      m.xFetch = x_fetch;
      m.xUnfetch = x_unfetch;
    }
  }
  g_methods[0] = g_methods[1];
  sqlite3_vfs& s = g_shim_vfs;
  s = sqlite3_vfs{};
  s.iVersion = 2;
  s.szOsFile = static_cast<int>(kShimHeader) + g_real_vfs->szOsFile;
  s.mxPathname = g_real_vfs->mxPathname;
  s.zName = "pipeflow-fault";
  s.xOpen = x_open;
  s.xDelete = v_delete;
  s.xAccess = v_access;
  s.xFullPathname = v_full;
  s.xDlOpen = v_dlopen;
  s.xDlError = v_dlerror;
  s.xDlSym = v_dlsym;
  s.xDlClose = v_dlclose;
  s.xRandomness = v_random;
  s.xSleep = v_sleep;
  s.xCurrentTime = v_time;
  s.xGetLastError = v_last_error;
  s.xCurrentTimeInt64 = v_time64;
  if (sqlite3_vfs_register(&s, 1) != SQLITE_OK) throw std::runtime_error("sqlite3_vfs_register failed");
}

/// Arms the fault for the library calls of one scope: counting from 0, write `fail_at` fails.
struct Armed {
  Armed(long fail_at, int code) {
    g_fault.seen = 0;
    for (auto& k : g_fault.by)
      for (auto& o : k) o = 0;
    g_fault.fired = false;
    g_fault.fired_op = g_fault.fired_kind = -1;
    g_fault.fail_at = fail_at;
    g_fault.code = code;
    g_fault.counting = true;
  }
  ~Armed() { g_fault.counting = false; }
};
/// The test's own reads and writes between library calls are not counted.
struct Paused {
  bool was = g_fault.counting.exchange(false);
  ~Paused() { g_fault.counting = was; }
};

// ============================================================================ the library, as the CLI uses it

/// The one place that opens a Store (the db API is being reshaped: adapt here).
db::Store open_store(const std::string& path, bool create) { return db::Store::open(path, {.create = create}); }

// ============================================================================ plain SQL on the test's side

struct Sql {
  sqlite3* db = nullptr;
  explicit Sql(const std::string& path, bool write = false) {
    const int flags = write ? SQLITE_OPEN_READWRITE : SQLITE_OPEN_READONLY;
    if (sqlite3_open_v2(path.c_str(), &db, flags, nullptr) != SQLITE_OK) {
      const std::string m = db ? sqlite3_errmsg(db) : "no memory";
      sqlite3_close(db);
      throw std::runtime_error(path + ": " + m);
    }
    sqlite3_busy_timeout(db, 10000);
  }
  ~Sql() { sqlite3_close(db); }
  Sql(const Sql&) = delete;
  Sql& operator=(const Sql&) = delete;

  /// Every row of `sql`, each cell as typed text; doubles as their 8 bytes in hex (exact).
  std::vector<std::string> rows(const std::string& sql) const {
    sqlite3_stmt* st = nullptr;
    if (sqlite3_prepare_v2(db, sql.c_str(), -1, &st, nullptr) != SQLITE_OK)
      throw std::runtime_error(std::string(sqlite3_errmsg(db)) + " [" + sql + "]");
    std::vector<std::string> out;
    int rc;
    while ((rc = sqlite3_step(st)) == SQLITE_ROW) {
      std::string row;
      for (int c = 0; c < sqlite3_column_count(st); ++c) {
        row += c ? "|" : "";
        switch (sqlite3_column_type(st, c)) {
          case SQLITE_INTEGER:
            row += 'i';
            row += std::to_string(sqlite3_column_int64(st, c));
            break;
          case SQLITE_FLOAT: {
            const double d = sqlite3_column_double(st, c);
            unsigned char b[8];
            std::memcpy(b, &d, 8);
            char hex[20];
            for (int k = 0; k < 8; ++k) std::snprintf(hex + 2 * k, 3, "%02x", b[k]);
            row += 'r';
            row += hex;
            break;
          }
          case SQLITE_TEXT:
            row += 't';
            row += reinterpret_cast<const char*>(sqlite3_column_text(st, c));
            break;
          case SQLITE_BLOB: {
            const auto* p = static_cast<const char*>(sqlite3_column_blob(st, c));
            row += 'b';
            row += std::to_string(sqlite3_column_bytes(st, c));
            row += ':';
            if (p) row.append(p, static_cast<std::size_t>(sqlite3_column_bytes(st, c)));
            break;
          }
          default: row += "n";
        }
      }
      out.push_back(std::move(row));
    }
    const std::string err = rc == SQLITE_DONE ? "" : sqlite3_errmsg(db);
    sqlite3_finalize(st);
    if (!err.empty()) throw std::runtime_error(err + " [" + sql + "]");
    return out;
  }
  std::string one(const std::string& sql) const {
    auto r = rows(sql);
    return r.empty() ? "" : r[0];
  }
  /// The single value of `sql` without its type letter ("" if no row).
  std::string value(const std::string& sql) const {
    const std::string v = one(sql);
    return v.empty() ? v : v.substr(1);
  }
  void exec(const std::string& sql) {
    char* msg = nullptr;
    if (sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &msg) != SQLITE_OK) {
      const std::string m = msg ? msg : "?";
      sqlite3_free(msg);
      throw std::runtime_error(m + " [" + sql + "]");
    }
  }
};

bool has_schema(const std::string& path) {
  if (!fs::exists(path)) return false;
  try {
    Sql s(path);
    return s.one("SELECT count(*) FROM sqlite_schema WHERE name = 'runs'") == "i1";
  } catch (const std::exception&) {
    return false;
  }
}

std::string integrity(const std::string& path) {
  Sql s(path);
  const auto r = s.rows("PRAGMA integrity_check");
  std::string all;  // "ok", or SQLite's list of problems
  for (const auto& x : r) all += (all.empty() ? "" : "; ") + x.substr(1);
  return all;
}

/// What must not depend on how a campaign got done: each table with the columns that must agree
/// (wall_seconds, attempts and timestamps left out), in a fixed order.
const std::vector<std::pair<std::string, std::string>> kCampaignTables = {
    {"campaigns", "SELECT name, spec_json FROM campaigns ORDER BY name"},
    {"campaign_axes", "SELECT campaign, position, path FROM campaign_axes ORDER BY 1, 2"},
    {"campaign_runs", "SELECT campaign, run_id, position, grid_json FROM campaign_runs ORDER BY 1, 2"},
    {"runs", "SELECT run_id, state, params_json, error, stop_reason, progress, engine_version FROM runs ORDER BY 1"},
    {"results", "SELECT run_id, name, value FROM results ORDER BY 1, 2"},
    {"series", "SELECT run_id, name, position, length, data FROM series ORDER BY 1, 2"},
    {"maps", "SELECT run_id, name, rows, cols, t0, dt, z0, dz, data FROM maps ORDER BY 1, 2"},
    {"checkpoints", "SELECT run_id, step, checksum, data FROM checkpoints ORDER BY run_id, step"},
};
using Dump = std::map<std::string, std::vector<std::string>>;

Dump dump(const std::string& path, const std::vector<std::pair<std::string, std::string>>& tables = kCampaignTables) {
  Sql s(path);
  Dump d;
  for (const auto& [name, sql] : tables) d[name] = s.rows(sql);
  return d;
}

/// "" if equal, else which tables differ and how many rows each has.
std::string diff(const Dump& want, const Dump& got) {
  std::string out;
  for (const auto& [name, rows] : want) {
    const auto it = got.find(name);
    if (it == got.end() || it->second != rows)
      out += (out.empty() ? "" : ", ") + name + " (" + std::to_string(rows.size()) + " rows expected, " +
             std::to_string(it == got.end() ? 0 : it->second.size()) + " found)";
  }
  return out;
}

// ============================================================================ forked cases

/// A case's report to the parent, as key=value lines.
struct Report {
  std::map<std::string, std::string> kv;
  std::vector<std::string> problems;
  std::string text() const {
    std::string t;
    auto clean = [](std::string s) {
      for (char& c : s)
        if (c == '\n' || c == '\t') c = ' ';
      return s;
    };
    for (const auto& [k, v] : kv) t += k + "\t" + clean(v) + "\n";
    for (const auto& p : problems) t += "problem\t" + clean(p) + "\n";
    return t;
  }
  static Report parse(const std::string& t) {
    Report r;
    std::istringstream in(t);
    std::string line;
    while (std::getline(in, line)) {
      const auto tab = line.find('\t');
      if (tab == std::string::npos) continue;
      const std::string k = line.substr(0, tab), v = line.substr(tab + 1);
      if (k == "problem") r.problems.push_back(v);
      else r.kv[k] = v;
    }
    return r;
  }
  long num(const std::string& k) const {
    const auto it = kv.find(k);
    return it == kv.end() ? -1 : std::atol(it->second.c_str());
  }
};

/// Runs `body` in a child process (stderr to `stderr_path`, a 300 s alarm); a crash, a hang or an
/// exception that escapes is reported as a problem.
Report in_child(const std::function<void(Report&)>& body, const std::string& stderr_path) {
  int p[2];
  if (pipe(p) != 0) throw std::runtime_error("pipe failed");
  std::fflush(nullptr);
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    close(p[0]);
    const int fd = ::open(stderr_path.c_str(), O_RDWR | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      dup2(fd, 2);
      close(fd);
    }
    alarm(300);
    Report r;
    try {
      body(r);
    } catch (const std::exception& e) {
      r.problems.push_back(std::string("uncaught exception: ") + e.what());
    }
    const std::string t = r.text();
    std::size_t off = 0;
    while (off < t.size()) {
      const ssize_t w = write(p[1], t.data() + off, t.size() - off);
      if (w <= 0) break;
      off += static_cast<std::size_t>(w);
    }
    close(p[1]);
    std::fflush(nullptr);
    _exit(0);
  }
  close(p[1]);
  std::string t;
  char buf[4096];
  ssize_t n;
  while ((n = read(p[0], buf, sizeof buf)) > 0) t.append(buf, static_cast<std::size_t>(n));
  close(p[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  Report r = Report::parse(t);
  if (WIFSIGNALED(status))
    r.problems.push_back(std::string("the process died of signal ") + std::to_string(WTERMSIG(status)) + " (" +
                         strsignal(WTERMSIG(status)) + ")" + (WTERMSIG(status) == SIGALRM ? ": hung for 300 s" : ""));
  else if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    r.problems.push_back("the process exited with status " + std::to_string(WEXITSTATUS(status)));
  return r;
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

std::string first_line(const std::string& s, std::size_t max = 240) {
  std::string l = s.substr(0, s.find('\n'));
  return l.size() > max ? l.substr(0, max) + "..." : l;
}

/// The SQLite message a failing write gives.
std::string sqlite_text(int code) { return code == SQLITE_FULL ? "database or disk is full" : "disk I/O error"; }
std::string code_name(int code) { return code == SQLITE_FULL ? "SQLITE_FULL" : "SQLITE_IOERR"; }

void copy_db(const std::string& from, const std::string& to) {
  for (const char* s : {"", "-wal", "-shm", "-journal", ".lock"}) fs::remove(to + s);
  fs::copy_file(from, to);
  // (A reader of a WAL-mode file leaves an empty -wal behind: harmless.)
  for (const char* s : {"-wal", "-journal"})
    if (fs::exists(from + s) && fs::file_size(from + s) > 0)
      throw std::runtime_error(from + " has a non-empty " + s + " file: not closed cleanly");
}

void remove_db(const std::string& path) {
  for (const char* s : {"", "-wal", "-shm", "-journal", ".lock"}) fs::remove(path + s);
}

/// Which N of 1..w to try: every one (PIPEFLOW_IO_SWEEP=full), every K-th (=K), or by default the
/// first and last `edge` and every `stride`-th in between, starting at `offset`.
std::vector<long> selection(long w, long edge, long stride, long offset, std::string* how) {
  const char* env = std::getenv("PIPEFLOW_IO_SWEEP");
  const std::string mode = env ? env : "";
  std::vector<long> out;
  if (mode == "full" || mode == "1") {
    for (long n = 1; n <= w; ++n) out.push_back(n);
    *how = "every N (PIPEFLOW_IO_SWEEP=full)";
    return out;
  }
  if (mode.rfind("n:", 0) == 0) {  // n:17,230: just these (to look at one N again)
    std::stringstream list(mode.substr(2));
    std::string item;
    while (std::getline(list, item, ','))
      if (const long n = std::atol(item.c_str()); n >= 1 && n <= w) out.push_back(n);
    *how = "N in " + mode.substr(2) + " (PIPEFLOW_IO_SWEEP=" + mode + ")";
    return out;
  }
  if (!mode.empty() && std::atol(mode.c_str()) > 1) {
    const long k = std::atol(mode.c_str());
    for (long n = 1 + offset % k; n <= w; n += k) out.push_back(n);
    *how = "every " + std::to_string(k) + "th N (PIPEFLOW_IO_SWEEP=" + mode + ")";
    return out;
  }
  for (long n = 1; n <= w; ++n)
    if (stride <= 1 || n <= edge || n > w - edge || (n - offset) % stride == 0) out.push_back(n);
  *how = stride <= 1 ? "every N"
                     : "N <= " + std::to_string(edge) + ", N > W - " + std::to_string(edge) + " and every " +
                           std::to_string(stride) + "th in between (PIPEFLOW_IO_SWEEP=full: every N)";
  return out;
}

// The campaign's default selection (ctest): its first and last kEdge writes (opening, registering,
// the first claim and checkpoint; the last finish and the close) and every kStride-th in between
// (a prime, so that the stride walks through the offsets within the repeating checkpoint
// transactions). The single operations are cheap: every N by default.
constexpr long kEdge = 12;
constexpr long kStride = 41;  // 23 until 18 Dec: 41 cuts the two campaign sweeps by a quarter of CI time

/// Tallies the outcomes of a sweep and prints its summary.
struct Tally {
  std::string label;
  long w = 0;
  std::map<std::string, long> outcomes;
  std::vector<std::string> problems;
  long tried = 0;
  void add(long n, const Report& r) {
    ++tried;
    const auto it = r.kv.find("outcome");
    const std::string o = it == r.kv.end() ? "(no report)" : it->second;
    const auto op = r.kv.find("fired");
    const std::string key = o + (op == r.kv.end() ? "" : " [" + op->second + "]");
    ++outcomes[key];
    if (const auto e = r.kv.find("example"); e != r.kv.end() && !examples.count(o)) examples[o] = e->second;
    for (const auto& p : r.problems) problems.push_back(label + " N=" + std::to_string(n) + ": " + p);
    max_attempts = std::max(max_attempts, r.num("max_attempts"));
  }
  long max_attempts = -1;
  std::map<std::string, std::string> examples;  // outcome -> the first message seen
  void print(double seconds, const std::string& how) const {
    std::printf("io sweep %s: W = %ld; %ld of them tried (%s) in %.1f s; %zu problems\n", label.c_str(), w, tried,
                how.c_str(), seconds, problems.size());
    for (const auto& [o, k] : outcomes) std::printf("io sweep %s:   %5ld x %s\n", label.c_str(), k, o.c_str());
    for (const auto& [o, e] : examples) std::printf("io sweep %s: e.g. %s: %s\n", label.c_str(), o.c_str(), e.c_str());
    if (max_attempts >= 0)
      std::printf("io sweep %s: at most %ld attempts for a run after the resume\n", label.c_str(), max_attempts);
    for (std::size_t i = 0; i < problems.size() && i < 40; ++i) std::printf("  %s\n", problems[i].c_str());
    std::fflush(stdout);
  }
};

std::string fired_text() {
  if (!g_fault.fired) return "";
  return std::string(kOpNames[g_fault.fired_op]) + " of the " + kKindNames[g_fault.fired_kind];
}

std::string writes_text() {
  std::string t;
  for (int k = 0; k < 5; ++k) {
    const long a = g_fault.by[k][0], b = g_fault.by[k][1], c = g_fault.by[k][2];
    if (a + b + c == 0) continue;
    t += (t.empty() ? "" : "; ") + std::string(kKindNames[k]) + ": " + std::to_string(a) + " writes, " +
         std::to_string(b) + " syncs, " + std::to_string(c) + " truncates";
  }
  return t;
}

// ============================================================================ the campaign

const char* const kSpec = R"({"name": "iofault",
 "description": "tests/faults/io_failure_test.cpp: a write of the results file fails",
 "base": {"pipe": {"length": 0.05, "aspect_ratio": 4},
          "species": [{"diameter": 0.0024, "density": 2650, "volume_share": 0.5},
                      {"diameter": 0.0018, "density": 2650, "volume_share": 0.5}],
          "initial": {"radial_speed": 0.2},
          "time": {"duration": 0.012, "transient": 0.004, "sample_interval": 0.003}},
 "grid": {"volume_fraction": [0.15, 0.25, 0.35]}})";

SchedulerOptions campaign_options() {
  SchedulerOptions o;
  o.threads = 1;             // one engine: the same sequence of writes every time
  o.checkpoint_every = 0;    // a checkpoint after every sample
  o.live = false;
  o.log_every = 1e9;         // no progress lines
  return o;
}

/// A trigger (test-only, in the results file) logs every update that sets a run's state to done
/// (committed ones only: a rolled-back finish takes its row with it), so a run finished twice
/// leaves two rows. Installed by the test between registration and run_campaign.
void install_done_log(const std::string& path) {
  Paused p;
  Sql s(path, true);
  s.exec("CREATE TABLE IF NOT EXISTS test_done_log (run_id TEXT NOT NULL);"
         "CREATE TRIGGER IF NOT EXISTS test_done_log_trigger AFTER UPDATE OF state ON runs "
         "WHEN NEW.state = 'done' BEGIN "
         "INSERT INTO test_done_log (run_id) VALUES (NEW.run_id); END;");
}

struct CampaignFixture {
  std::string dir, spec_path;
  Campaign campaign;
  std::vector<db::Store::NewRun> new_runs;
  std::vector<std::string> axes;
};

CampaignFixture make_fixture(const std::string& dir) {
  CampaignFixture f;
  f.dir = dir;
  f.spec_path = dir + "/spec.json";
  std::ofstream(f.spec_path) << kSpec;
  f.campaign = load_campaign(f.spec_path);
  for (const auto& r : f.campaign.runs) {
    db::Store::NewRun n{r.run_id, r.params.dump(), {}};
    for (const auto& [path, value] : r.grid_values) n.grid_values[path] = value.dump();
    f.new_runs.push_back(std::move(n));
  }
  for (const auto& a : f.campaign.axes) f.axes.push_back(a.path);
  return f;
}

struct Session {
  std::string phase;  // "" (completed), "open/register", "run_campaign"
  std::string error;  // the StoreError's message
  std::string other;  // any other exception
  SchedulerReport report;
  std::string err_text;  // what the library wrote on stderr
};

/// What `pipeflow run SPEC --db F --threads 1 --checkpoint-every 0` does (register = true), or
/// `pipeflow resume --db F` (register = false).
Session session(const CampaignFixture& f, const std::string& db, bool register_campaign) {
  Session s;
  std::fflush(stderr);
  const off_t before = lseek(2, 0, SEEK_END);  // the child's stderr is a file (in_child)
  try {
    RunLock lock(db);
    if (register_campaign) {
      try {
        db::Store store = open_store(db, true);
        store.register_campaign(f.campaign.name, f.campaign.spec.dump(), f.axes, f.new_runs);
      } catch (const db::StoreError& e) {
        s.phase = "open/register";
        s.error = e.what();
      }
      if (s.phase.empty()) install_done_log(db);
    }
    if (s.phase.empty()) {
      try {
        s.report = run_campaign(db, f.campaign.name, campaign_options());
      } catch (const db::StoreError& e) {
        s.phase = "run_campaign";
        s.error = e.what();
      }
    }
  } catch (const std::exception& e) {
    s.other = e.what();
  }
  std::fflush(stderr);
  const off_t after = lseek(2, 0, SEEK_END);
  if (before >= 0 && after > before) {
    std::string all(static_cast<std::size_t>(after - before), '\0');
    [[maybe_unused]] auto n = pread(2, all.data(), all.size(), before);
    s.err_text = all;
  }
  return s;
}

/// Checks of a results file right after a failed session: intact, and every run either done with
/// exactly the reference's results or not done and without any.
void check_after_failure(const std::string& db, const Dump& ref, Report& r) {
  if (!has_schema(db)) return;  // the first open failed: nothing to check yet
  const std::string ic = integrity(db);
  if (ic != "ok") r.problems.push_back("after the failure: integrity_check: " + ic);
  Sql s(db);
  for (const auto& row : s.rows("SELECT run_id, state FROM runs ORDER BY run_id")) {
    const std::string id = row.substr(1, row.find('|') - 1), state = row.substr(row.find('|') + 2);
    if (state == "failed") r.problems.push_back("after the failure: run " + id + " marked failed");
    for (const char* table : {"results", "series", "maps"}) {
      const auto mine = s.rows(std::string("SELECT * FROM ") + table + " WHERE run_id = '" + id + "' ORDER BY name");
      if (state != "done" && !mine.empty())
        r.problems.push_back("after the failure: run " + id + " is " + state + " but has " + table);
      if (state == "done") {
        // The reference's rows of this run (the dump's column order is the table's for these three).
        std::vector<std::string> want;
        for (const auto& x : ref.at(table))
          if (x.rfind("t" + id + "|", 0) == 0) want.push_back(x);
        const auto got = s.rows(std::string(table == std::string("results")     ? "SELECT run_id, name, value"
                                            : table == std::string("series")    ? "SELECT run_id, name, position, length, data"
                                                                                : "SELECT run_id, name, rows, cols, t0, dt, z0, dz, data") +
                                " FROM " + table + " WHERE run_id = '" + id + "' ORDER BY 1, 2");
        if (got != want) r.problems.push_back("after the failure: run " + id + " is done but its " + table + " differ");
      }
    }
  }
}

/// The final checks: equal to the reference, intact, each run finished once.
void check_final(const std::string& db, const Dump& ref, Report& r) {
  if (!has_schema(db)) {
    r.problems.push_back("after the resume: no results file");
    return;
  }
  const std::string ic = integrity(db);
  if (ic != "ok") r.problems.push_back("after the resume: integrity_check: " + ic);
  const std::string d = diff(ref, dump(db));
  if (!d.empty()) r.problems.push_back("after the resume: differs from the uninterrupted file: " + d);
  Sql s(db);
  const auto twice = s.rows("SELECT run_id, count(*) FROM test_done_log GROUP BY run_id HAVING count(*) <> 1");
  if (!twice.empty()) r.problems.push_back("a run was finished more than once: " + twice[0]);
  const std::string n = s.one("SELECT count(DISTINCT run_id) FROM test_done_log");
  if (n != "i3") r.problems.push_back("done log holds " + n + " runs, expected 3");
  // An attempt cut short from outside (the database failing, not the run) is given back (release,
  // requeue_running; db/store.hpp): every run ends with the one attempt that finished it.
  r.kv["max_attempts"] = s.value("SELECT max(attempts) FROM runs");
  const std::string other = s.value("SELECT count(*) FROM runs WHERE attempts <> 1");
  if (other != "0") r.problems.push_back(other + " runs with attempts other than 1 (max " + r.kv["max_attempts"] + ")");
}

/// One N of the campaign sweep (in the child).
void campaign_case(const CampaignFixture& f, const Dump& ref, long n, int code, Report& r) {
  const std::string db = f.dir + "/case.sqlite";
  remove_db(db);
  Session first;
  {
    Armed armed(n, code);
    first = session(f, db, true);
  }
  const bool fired = g_fault.fired;
  r.kv["fired"] = fired_text();
  const std::string want = sqlite_text(code);
  if (!first.other.empty()) r.problems.push_back("an exception other than StoreError: " + first.other);
  if (first.report.failed) r.problems.push_back(std::to_string(first.report.failed) + " runs reported failed");
  const bool scheduler_said = contains(first.err_text, "results database error");
  if (!first.phase.empty()) {
    r.kv["outcome"] = "StoreError from " + first.phase;
    if (!contains(first.error, want) || !contains(first.error, db))
      r.problems.push_back("unclear StoreError (want the file and '" + want + "'): " + first_line(first.error));
    if (!fired) r.problems.push_back("a StoreError although no write failed: " + first_line(first.error));
  } else if (scheduler_said || first.report.unsaved || first.report.interrupted) {
    // "pipeflow: error: run ID: WHAT: results database error: ..." (sweep/scheduler.cpp)
    std::string what = "?";
    const auto e = first.err_text.find(": results database error");
    if (e != std::string::npos) {
      const auto b = first.err_text.rfind(": ", e - 1);
      if (b != std::string::npos) what = first.err_text.substr(b + 2, e - b - 2);
    }
    r.kv["outcome"] = "run_campaign stopped, results database error in: " + what;
    if (!scheduler_said || !contains(first.err_text, want) || !contains(first.err_text, "pipeflow resume --db"))
      r.problems.push_back("the scheduler stopped without a clear message: " + first_line(first.err_text, 400));
    if (first.report.done + first.report.unsaved + first.report.interrupted + first.report.skipped != 3)
      r.problems.push_back("report does not account for the 3 runs");
  } else if (first.report.done == 3) {
    r.kv["outcome"] = !fired ? "completed (fault not reached)"
                      : contains(first.err_text, "progress failed") ? "completed (a progress update failed: a warning)"
                                                                     : "completed (SQLite absorbed the failure)";
  } else {
    r.kv["outcome"] = "incomplete without an error";
    r.problems.push_back("session ended with " + std::to_string(first.report.done) + " done and no error");
  }
  if (!first.error.empty()) r.kv["example"] = first_line(first.error, 300);
  else if (scheduler_said) r.kv["example"] = first_line(first.err_text.substr(first.err_text.find("pipeflow: error:")), 300);
  check_after_failure(db, ref, r);
  // Fault off: resume (or run again, if the campaign never got registered).
  const bool registered = first.phase != "open/register";
  Session again = session(f, db, !registered);
  if (!again.other.empty() || !again.error.empty())
    r.problems.push_back("the resume failed: " + first_line(again.other + again.error));
  if (again.report.failed || again.report.unsaved) r.problems.push_back("the resume left runs failed or unsaved");
  if (first.report.done + again.report.done != 3)
    r.problems.push_back("done in the two sessions: " + std::to_string(first.report.done) + " + " +
                         std::to_string(again.report.done) + ", expected 3 in all");
  check_final(db, ref, r);
}

// ============================================================================ the suite

class IoFailure : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    install_fault_vfs();
    char tmpl[] = "/tmp/pf-iofault-XXXXXX";
    dir_ = mkdtemp(tmpl);
  }
  static void TearDownTestSuite() {
    std::error_code ec;
    if (!dir_.empty() && !std::getenv("PIPEFLOW_IO_KEEP")) fs::remove_all(dir_, ec);
  }
  static std::string dir_;

  /// The uninterrupted campaign (counted): its file is the reference; W = its writes.
  static const Report& campaign_reference() {
    static Report ref;
    static bool done = false;
    if (done) return ref;
    done = true;
    ref = in_child(
        [](Report& r) {
          const CampaignFixture f = make_fixture(dir_);
          const std::string db = dir_ + "/reference.sqlite";
          remove_db(db);
          const auto t0 = std::chrono::steady_clock::now();
          Session s;
          {
            Armed armed(0, SQLITE_IOERR);
            s = session(f, db, true);
            r.kv["w"] = std::to_string(g_fault.seen.load());
            r.kv["writes"] = writes_text();
          }
          r.kv["seconds"] = std::to_string(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
          if (!s.phase.empty() || !s.other.empty() || s.report.done != 3)
            r.problems.push_back("reference session: " + s.phase + " " + s.error + s.other + " done " +
                                 std::to_string(s.report.done));
          const std::string ic = integrity(db);
          if (ic != "ok") r.problems.push_back("reference: integrity_check " + ic);
          Sql q(db);
          r.kv["checkpoint_rows"] = q.value("SELECT count(*) FROM checkpoints");
          r.kv["results"] = q.value("SELECT count(*) FROM results");
          r.kv["series"] = q.value("SELECT count(*) FROM series");
          r.kv["maps"] = q.value("SELECT count(*) FROM maps");
        },
        dir_ + "/reference.stderr");
    return ref;
  }

  void campaign_sweep(int code, long offset) {
    const Report& ref = campaign_reference();
    ASSERT_TRUE(ref.problems.empty()) << ref.problems[0];
    const long w = ref.num("w");
    ASSERT_GT(w, 10);
    std::printf("io sweep campaign: uninterrupted session: W = %ld (%s) in %s s; %s results, %s series, %s maps\n", w,
                ref.kv.at("writes").c_str(), ref.kv.at("seconds").c_str(), ref.kv.at("results").c_str(),
                ref.kv.at("series").c_str(), ref.kv.at("maps").c_str());
    std::string how;
    const auto ns = selection(w, kEdge, kStride, offset, &how);
    Tally t;
    t.label = "campaign " + code_name(code);
    t.w = w;
    const auto t0 = std::chrono::steady_clock::now();
    for (const long n : ns) {
      const Report r = in_child(
          [&](Report& rep) {
            const CampaignFixture f = make_fixture(dir_);
            const Dump reference = dump(dir_ + "/reference.sqlite");
            campaign_case(f, reference, n, code, rep);
          },
          dir_ + "/case.stderr");
      t.add(n, r);
    }
    t.print(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), how);
    // Every N up to W must have reached its write (the sessions are deterministic: 1 engine).
    for (const auto& [o, k] : t.outcomes)
      EXPECT_FALSE(contains(o, "not reached")) << k << " of the N <= W did not reach their write: " << o;
    EXPECT_TRUE(t.problems.empty()) << t.problems.size() << " problems; the first: " << t.problems[0];
  }

  /// A single Store operation on an existing file (prepared once, copied fresh for every N):
  /// `op` fails at write N; the file must then hold the state from before or from after, as the
  /// call reported; a retry gives the state after.
  void operation_sweep(const std::string& label, const std::function<void(const std::string&)>& prepare,
                       const std::function<void(const std::string&)>& op,
                       const std::vector<std::pair<std::string, std::string>>& tables, int code, long offset) {
    const std::string base = dir_ + "/" + label;
    // Prepare, then the reference "after" state and W, each in a child.
    Report prep = in_child(
        [&](Report& r) {
          prepare(base);
          copy_db(base + ".sqlite", base + "-after.sqlite");
          {
            Armed armed(0, code);
            op(base + "-after.sqlite");
            r.kv["w"] = std::to_string(g_fault.seen.load());
            r.kv["writes"] = writes_text();
          }
          if (dump(base + ".sqlite", tables) == dump(base + "-after.sqlite", tables))
            r.problems.push_back("the operation changed nothing");
        },
        base + ".stderr");
    ASSERT_TRUE(prep.problems.empty()) << prep.problems[0];
    const long w = prep.num("w");
    ASSERT_GT(w, 2);
    std::printf("io sweep %s: W = %ld (%s)\n", label.c_str(), w, prep.kv.at("writes").c_str());
    std::string how;
    const auto ns = selection(w, kEdge, 1, offset, &how);
    Tally t;
    t.label = label + " " + code_name(code);
    t.w = w;
    const auto t0 = std::chrono::steady_clock::now();
    for (const long n : ns) {
      const Report r = in_child(
          [&](Report& rep) {
            const std::string f = base + "-case.sqlite";
            copy_db(base + ".sqlite", f);
            const Dump before = dump(f, tables), after = dump(base + "-after.sqlite", tables);
            std::string error, other;
            {
              Armed armed(n, code);
              try {
                op(f);
              } catch (const db::StoreError& e) {
                error = e.what();
              } catch (const std::exception& e) {
                other = e.what();
              }
            }
            rep.kv["fired"] = fired_text();
            if (!other.empty()) rep.problems.push_back("an exception other than StoreError: " + other);
            const std::string ic = integrity(f);
            if (ic != "ok") rep.problems.push_back("integrity_check: " + ic);
            const Dump now = dump(f, tables);
            if (!error.empty()) {
              rep.kv["outcome"] = "StoreError";
              rep.kv["example"] = first_line(error, 300);
              if (!contains(error, sqlite_text(code)))
                rep.problems.push_back("unclear StoreError (want '" + sqlite_text(code) + "'): " + first_line(error));
              if (now != before)
                rep.problems.push_back(now == after ? "StoreError, but the operation was done (ghost commit)"
                                                    : "StoreError and a state neither before nor after: " + diff(before, now));
              try {
                op(f);  // the fault is off: retry
              } catch (const std::exception& e) {
                rep.problems.push_back(std::string("the retry failed: ") + e.what());
              }
            } else {
              rep.kv["outcome"] = g_fault.fired ? "no error (SQLite absorbed the failure)" : "no error (fault not reached)";
              if (now != after) rep.problems.push_back("no error, but the state is not the one after: " + diff(after, now));
            }
            const std::string d = diff(after, dump(f, tables));
            if (!d.empty()) rep.problems.push_back("after the retry: differs from the reference: " + d);
            const std::string ic2 = integrity(f);
            if (ic2 != "ok") rep.problems.push_back("after the retry: integrity_check: " + ic2);
          },
          base + "-case.stderr");
      t.add(n, r);
    }
    t.print(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), how);
    for (const auto& [o, k] : t.outcomes)
      EXPECT_FALSE(contains(o, "not reached")) << k << " of the N <= W did not reach their write: " << o;
    EXPECT_TRUE(t.problems.empty()) << t.problems.size() << " problems; the first: " << t.problems[0];
  }
};
std::string IoFailure::dir_;

TEST_F(IoFailure, CampaignSurvivesEveryWriteFailingWithIoerr) { campaign_sweep(SQLITE_IOERR, 0); }
TEST_F(IoFailure, CampaignSurvivesEveryWriteFailingWithFull) { campaign_sweep(SQLITE_FULL, kStride / 2); }

// ---- one checkpoint write: run r0 of a registered campaign is running with two checkpoints; the
// third (a 64 KiB blob, 17 pages) replaces the older one.
std::vector<std::uint8_t> blob(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::vector<std::uint8_t> b(n);
  for (auto& x : b) x = static_cast<std::uint8_t>(rng());
  return b;
}
db::Store::NewRun plain_run(const std::string& id) { return {id, R"({"id":")" + id + "\"}", {{"k", "\"" + id + "\""}}}; }

const std::vector<std::pair<std::string, std::string>> kCheckpointTables = {
    {"runs", "SELECT run_id, state, attempts FROM runs ORDER BY 1"},
    {"checkpoints", "SELECT id, run_id, step, checksum, data FROM checkpoints ORDER BY id"},
};

void prepare_checkpoint_file(const std::string& base) {
  remove_db(base + ".sqlite");
  db::Store s = open_store(base + ".sqlite", true);
  s.register_campaign("ck", R"({"name":"ck"})", {"k"}, {plain_run("r0"), plain_run("r1")});
  if (!s.claim("r0")) throw std::runtime_error("claim failed");
  s.save_checkpoint("r0", 100, blob(64 * 1024, 1));
  s.save_checkpoint("r0", 200, blob(64 * 1024, 2));
}
void one_checkpoint(const std::string& path) {
  db::Store s = open_store(path, false);
  s.save_checkpoint("r0", 300, blob(64 * 1024, 3));
}

TEST_F(IoFailure, SaveCheckpointSurvivesEveryWriteFailing) {
  for (const int code : {SQLITE_IOERR, SQLITE_FULL})
    operation_sweep(std::string("checkpoint-") + (code == SQLITE_FULL ? "full" : "ioerr"), prepare_checkpoint_file,
                    one_checkpoint, kCheckpointTables, code, 0);
}

// ---- one merge: the target has campaign "m" with r0 done; the shard has r1, r2 done, r0 pending,
// and a second campaign "x" with r3 done (a run new to the target).
db::RunResults fake_results(unsigned seed) {
  db::RunResults r;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  r.scalars = {{"mass_flux_mean", u(rng)}, {"mass_flux_stderr", u(rng)}, {"regime", 2}};
  for (const char* name : {"time", "mass_flux", "momentum_z", "kinetic_translational", "kinetic_rotational",
                           "pair_contacts", "wall_contacts", "texture_contacts", "max_overlap_ratio",
                           "wall_force_z", "wall_impulse_z"}) {
    db::SeriesColumn c{name, {}};
    for (int k = 0; k < 60; ++k) c.values.push_back(u(rng));
    r.series.push_back(std::move(c));
  }
  for (int sp = 0; sp < 2; ++sp) {
    db::SpaceTimeMap m;
    m.name = "density_s" + std::to_string(sp);
    m.rows = 60;
    m.cols = 25;
    m.t0 = 0.002;
    m.dt = 0.002;
    m.z0 = 0.001;
    m.dz = 0.002;
    for (int k = 0; k < m.rows * m.cols; ++k) m.data.push_back(static_cast<float>(u(rng)));
    r.maps.push_back(std::move(m));
  }
  r.stop_reason = "duration";
  r.wall_seconds = 1.5;
  r.engine_version = "test";
  return r;
}

const std::vector<std::pair<std::string, std::string>> kMergeTables = {
    {"campaigns", "SELECT * FROM campaigns ORDER BY name"},
    {"campaign_axes", "SELECT * FROM campaign_axes ORDER BY 1, 2"},
    {"campaign_runs", "SELECT * FROM campaign_runs ORDER BY 1, 2"},
    {"runs", "SELECT * FROM runs ORDER BY run_id"},
    {"results", "SELECT * FROM results ORDER BY 1, 2"},
    {"series", "SELECT * FROM series ORDER BY 1, 2"},
    {"maps", "SELECT * FROM maps ORDER BY 1, 2"},
    {"checkpoints", "SELECT id, run_id, step, checksum, data FROM checkpoints ORDER BY id"},
};

void prepare_merge_files(const std::string& base) {
  remove_db(base + ".sqlite");
  remove_db(base + "-shard.sqlite");
  {
    db::Store t = open_store(base + ".sqlite", true);
    t.register_campaign("m", R"({"name":"m"})", {"k"}, {plain_run("r0"), plain_run("r1"), plain_run("r2")});
    t.claim("r0");
    t.finish("r0", fake_results(10));
    t.claim("r1");
    t.save_checkpoint("r1", 50, blob(20000, 7));  // r1 is running here: the shard's done r1 replaces it
  }
  db::Store s = open_store(base + "-shard.sqlite", true);
  s.register_campaign("m", R"({"name":"m"})", {"k"}, {plain_run("r0"), plain_run("r1"), plain_run("r2")});
  s.register_campaign("x", R"({"name":"x"})", {"k"}, {plain_run("r3")});
  for (const char* id : {"r1", "r2", "r3"}) {
    s.claim(id);
    s.finish(id, fake_results(static_cast<unsigned>(id[1])));
  }
}
void one_merge(const std::string& target) {
  // The shard sits beside the prepared target: <dir>/merge-shard.sqlite. Merging only reads it.
  const std::string shard = fs::path(target).parent_path().string() + "/merge-shard.sqlite";
  Dump before;
  {
    Paused p;
    before = dump(shard, kMergeTables);
  }
  {
    db::Store t = open_store(target, false);
    t.merge_from(shard);
  }
  Paused p;
  if (dump(shard, kMergeTables) != before) throw std::runtime_error("merge_from changed the shard");
}

TEST_F(IoFailure, MergeSurvivesEveryWriteFailing) {
  for (const int code : {SQLITE_IOERR, SQLITE_FULL})
    operation_sweep("merge", prepare_merge_files, one_merge, kMergeTables, code, 0);
}

}  // namespace
}  // namespace pipeflow
