"""Shared helpers of the fault-injection tests (tests/faults/*.py): running pipeflow, pass/fail
tallies, the campaign specs, comparing two results files bit for bit, checking a results file's
invariants, reading SQLite's WAL file and the locks a process holds (/proc/locks), and stopping a
process to see where it is. Standard library only (Python >= 3.8). See docs/faults.md."""

import hashlib
import json
import os
import signal
import sqlite3
import struct
import subprocess
import sys
import time
import zlib

# ------------------------------------------------------------------------------ tallies


class Tally:
    """Counts checks; prints one FAIL line per failed check and `N passed, M failed` at the end."""

    def __init__(self):
        self.passed = 0
        self.failed = 0

    def check(self, condition, what):
        if condition:
            self.passed += 1
        else:
            self.failed += 1
            print(f"FAIL: {what}", flush=True)
        return bool(condition)

    def ok(self):
        self.passed += 1

    def bad(self, what):
        self.check(False, what)

    def finish(self):
        print(f"{self.passed} passed, {self.failed} failed", flush=True)
        return 0 if self.failed == 0 else 1


def log(*args):
    print(*args, flush=True)


# ------------------------------------------------------------------------------ pipeflow


def run(binary, *args, timeout=600, env=None, preexec=None):
    """Runs `pipeflow ARGS`; returns CompletedProcess (text stdout/stderr)."""
    return subprocess.run([binary, *map(str, args)], capture_output=True, text=True, timeout=timeout,
                          env=env, preexec_fn=preexec)


def query(binary, db, sql):
    """Rows of `pipeflow query --sql SQL --format json` (a list of dicts); raises on failure."""
    p = run(binary, "query", "--db", db, "--sql", sql, "--format", "json", timeout=120)
    if p.returncode != 0:
        raise RuntimeError(f"pipeflow query failed ({p.returncode}): {p.stderr.strip()}")
    return json.loads(p.stdout)


def query_csv(binary, db, sql):
    p = run(binary, "query", "--db", db, "--sql", sql, "--format", "csv", timeout=120)
    if p.returncode != 0:
        raise RuntimeError(f"pipeflow query failed ({p.returncode}): {p.stderr.strip()}")
    return p.stdout


def connect_ro(db):
    """A read-only connection (also works right after a crash: WAL recovery happens in -shm)."""
    con = sqlite3.connect(f"file:{db}?mode=ro", uri=True, timeout=30)
    return con


# ------------------------------------------------------------------------------ specs


def campaign_spec(name, seeds, fractions=(0.15, 0.25, 0.35), duration=0.08, textures=None):
    """A campaign of short runs of a short bidisperse pipe (two species, so two density maps per
    run): volume fraction x texture x initial seed."""
    if textures is None:
        textures = [{"kind": "none"}, {"kind": "rings", "pitch": 0.01}]
    return {
        "name": name,
        "description": "fault-injection test campaign (tests/faults)",
        "base": {
            "pipe": {"length": 0.05, "aspect_ratio": 4},
            "species": [{"diameter": 0.0024, "density": 2650, "volume_share": 0.5},
                        {"diameter": 0.0018, "density": 2650, "volume_share": 0.5}],
            "initial": {"radial_speed": 0.2},
            "time": {"duration": duration, "transient": duration / 3, "sample_interval": 0.002},
        },
        "grid": {"volume_fraction": list(fractions), "pipe.texture": textures,
                 "initial.seed": list(seeds)},
    }


def write_spec(path, spec):
    with open(path, "w") as f:
        json.dump(spec, f, indent=1)
    return path


# ------------------------------------------------------------------------------ comparing


def _bits(value):
    """A REAL as its 8 bytes (NULL = NaN in pipeflow files stays None): exact comparison."""
    return None if value is None else struct.pack("<d", value)


def result_tables(db):
    """Everything a finished campaign produced that must not depend on how it was run (threads,
    kills, resumes): scalar results (as bits), series, maps and the runs' final state. Wall times,
    attempts and timestamps are left out."""
    con = connect_ro(db)
    try:
        out = {
            "runs": con.execute("SELECT run_id, state, stop_reason, progress, engine_version FROM runs "
                                "ORDER BY run_id").fetchall(),
            "results": [(r, n, _bits(v)) for r, n, v in
                        con.execute("SELECT run_id, name, value FROM results ORDER BY run_id, name")],
            "series": con.execute("SELECT run_id, name, position, length, data FROM series "
                                  "ORDER BY run_id, name").fetchall(),
            "maps": con.execute("SELECT run_id, name, rows, cols, t0, dt, z0, dz, data FROM maps "
                                "ORDER BY run_id, name").fetchall(),
        }
    finally:
        con.close()
    return out


def compare_results(tally, binary, ref_db, db, label):
    """Bit-for-bit comparison of two results files: through `pipeflow query` (hex of every series
    and map blob, scalars printed with %!.17g, 17 significant digits) and through Python's sqlite3 (every
    column, doubles compared as bits). Returns True if identical."""
    same = True
    sqls = {
        "results": "SELECT run_id, name, printf('%!.17g', value) FROM results ORDER BY run_id, name",
        "series": "SELECT run_id, name, position, length, hex(data) FROM series ORDER BY run_id, name",
        "maps": "SELECT run_id, name, rows, cols, printf('%!.17g|%!.17g|%!.17g|%!.17g', t0, dt, z0, dz), hex(data) "
                "FROM maps ORDER BY run_id, name",
    }
    for what, sql in sqls.items():
        a = query_csv(binary, ref_db, sql)
        b = query_csv(binary, db, sql)
        ok = a == b and a.count("\n") > 2
        same &= tally.check(ok, f"{label}: {what} differ from the uninterrupted reference (pipeflow query, "
                                f"{a.count(chr(10)) - 1} vs {b.count(chr(10)) - 1} rows)")
    ta, tb = result_tables(ref_db), result_tables(db)
    for what in ta:
        ok = ta[what] == tb[what]
        if not ok:
            da = {row[:2]: row for row in ta[what]}
            db_ = {row[:2]: row for row in tb[what]}
            diff = [k for k in sorted(set(da) | set(db_)) if da.get(k) != db_.get(k)]
            what = f"{what} ({len(diff)} rows differ, e.g. {diff[:3]})"
        same &= tally.check(ok, f"{label}: {what} differ from the reference (sqlite3, bitwise)")
    return same


# ------------------------------------------------------------------------------ invariants


def run_digest(con, run_id):
    """SHA-256 over a run's results, series, maps and finished_at: changes if the run is ever
    finished (written) again."""
    h = hashlib.sha256()
    for row in con.execute("SELECT finished_at, stop_reason FROM runs WHERE run_id = ?", (run_id,)):
        h.update(repr(row).encode())
    for n, v in con.execute("SELECT name, value FROM results WHERE run_id = ? ORDER BY name", (run_id,)):
        h.update(n.encode() + (_bits(v) or b"null"))
    for n, d in con.execute("SELECT name, data FROM series WHERE run_id = ? ORDER BY name", (run_id,)):
        h.update(n.encode() + d)
    for n, d in con.execute("SELECT name, data FROM maps WHERE run_id = ? ORDER BY name", (run_id,)):
        h.update(n.encode() + d)
    return h.hexdigest()


def result_shapes(reference):
    """{run_id: (scalar results, series, maps)} of the done runs of a reference results file."""
    con = connect_ro(reference)
    try:
        return {r: (a, b, c) for r, a, b, c in con.execute(
            "SELECT run_id, (SELECT count(*) FROM results x WHERE x.run_id = r.run_id), "
            "(SELECT count(*) FROM series x WHERE x.run_id = r.run_id), "
            "(SELECT count(*) FROM maps x WHERE x.run_id = r.run_id) FROM runs r WHERE state = 'done'")}
    finally:
        con.close()


def check_invariants(db, reference, previous=None, allow_failed=False):
    """The invariants that must hold in a results file at ANY moment, e.g. right after a SIGKILL
    (read-only; returns (problems, snapshot)):
    - PRAGMA integrity_check = ok, foreign_key_check empty;
    - every run is pending, running or done (a kill is never a run failure);
    - a done run has finished_at, as many scalars, series and maps as the same run in the
      uninterrupted `reference` file (so the counts follow what the engine and the analysis write),
      and no checkpoints; a run that is not done has no results, series or maps;
    - at most 2 checkpoints per run, each with a matching CRC-32, none of a run that is not in the
      database;
    - a run done in `previous` (an earlier snapshot) is still done with the same digest (finished
      once, never written again).
    snapshot = {run_id: (state, digest or None, n_checkpoints, newest checkpoint step)}."""
    problems = []
    shapes = result_shapes(reference)
    con = connect_ro(db)
    try:
        ic = con.execute("PRAGMA integrity_check").fetchall()
        if ic != [("ok",)]:
            problems.append(f"integrity_check: {ic[:5]}")
        fk = con.execute("PRAGMA foreign_key_check").fetchall()
        if fk:
            problems.append(f"foreign_key_check: {fk[:5]}")
        snap = {}
        rows = con.execute("SELECT run_id, state, finished_at, "
                           "(SELECT count(*) FROM results x WHERE x.run_id = r.run_id), "
                           "(SELECT count(*) FROM series x WHERE x.run_id = r.run_id), "
                           "(SELECT count(*) FROM maps x WHERE x.run_id = r.run_id), "
                           "(SELECT count(*) FROM checkpoints x WHERE x.run_id = r.run_id), "
                           "(SELECT max(step) FROM checkpoints x WHERE x.run_id = r.run_id) "
                           "FROM runs r").fetchall()
        for run_id, state, finished, nres, nser, nmap, nck, ckstep in rows:
            okstates = ("pending", "running", "done") + (("failed",) if allow_failed else ())
            if state not in okstates:
                problems.append(f"run {run_id} is {state}")
            if state == "done":
                if not finished:
                    problems.append(f"done run {run_id} has no finished_at")
                want = shapes.get(run_id)
                if want is None:
                    problems.append(f"done run {run_id} is not done in the reference file")
                elif (nres, nser, nmap) != want:
                    problems.append(f"done run {run_id} has {nres} results, {nser} series, {nmap} maps "
                                    f"(the reference: {want[0]}, {want[1]}, {want[2]})")
                if nck:
                    problems.append(f"done run {run_id} still has {nck} checkpoints (orphaned)")
            elif nres or nser or nmap:
                problems.append(f"{state} run {run_id} has results ({nres}, {nser}, {nmap}) but is not done")
            if nck > 2:
                problems.append(f"run {run_id} has {nck} checkpoints (at most 2 are kept)")
            snap[run_id] = (state, run_digest(con, run_id) if state == "done" else None, nck, ckstep)
        orphans = con.execute("SELECT count(*) FROM checkpoints WHERE run_id NOT IN (SELECT run_id FROM runs)"
                              ).fetchone()[0]
        if orphans:
            problems.append(f"{orphans} checkpoints of unknown runs")
        for run_id, step, checksum, data in con.execute("SELECT run_id, step, checksum, data FROM checkpoints"):
            if zlib.crc32(data) != checksum:
                problems.append(f"checkpoint of {run_id} at step {step}: CRC-32 mismatch")
        if previous:
            for run_id, (state, digest, _, _) in previous.items():
                if state == "done":
                    now = snap.get(run_id)
                    if now is None or now[0] != "done":
                        problems.append(f"run {run_id} was done and is now {now and now[0]}")
                    elif now[1] != digest:
                        problems.append(f"run {run_id} was written again after it was done (digest changed)")
    finally:
        con.close()
    return problems, snap


# ------------------------------------------------------------------------------ the WAL file

WAL_MAGIC = (0x377F0682, 0x377F0683)


def wal_state(db):
    """Reads DB-wal as SQLite's recovery would: the frames whose salts match the header and whose
    cumulative checksums verify. Returns a dict: frames (valid), committed (frames up to and
    including the last commit frame), torn (valid frames after the last commit frame: a transaction
    whose pages were being written when the process died; recovery discards them), bytes.
    None if there is no WAL file (or it is shorter than its header)."""
    path = db + "-wal"
    try:
        with open(path, "rb") as f:
            data = f.read()
    except FileNotFoundError:
        return None
    if len(data) < 32:
        return {"frames": 0, "committed": 0, "torn": 0, "bytes": len(data)}
    magic, _version, page, _seq, salt1, salt2, c1, c2 = struct.unpack(">8I", data[:32])
    if magic not in WAL_MAGIC:
        return {"frames": 0, "committed": 0, "torn": 0, "bytes": len(data), "bad_magic": True}
    order = ">" if magic & 1 else "<"

    def checksum(chunk, s1, s2):
        words = struct.unpack(f"{order}{len(chunk) // 4}I", chunk)
        for i in range(0, len(words), 2):
            s1 = (s1 + words[i] + s2) & 0xFFFFFFFF
            s2 = (s2 + words[i + 1] + s1) & 0xFFFFFFFF
        return s1, s2

    s1, s2 = checksum(data[:24], 0, 0)
    if (s1, s2) != (c1, c2):
        return {"frames": 0, "committed": 0, "torn": 0, "bytes": len(data), "bad_header": True}
    frames = committed = 0
    off = 32
    size = 24 + page
    while off + size <= len(data):
        _pgno, commit, fs1, fs2, fc1, fc2 = struct.unpack(">6I", data[off:off + 24])
        if (fs1, fs2) != (salt1, salt2):
            break
        s1, s2 = checksum(data[off:off + 8], s1, s2)
        s1, s2 = checksum(data[off + 24:off + size], s1, s2)
        if (s1, s2) != (fc1, fc2):
            break
        frames += 1
        if commit:
            committed = frames
        off += size
    return {"frames": frames, "committed": committed, "torn": frames - committed, "bytes": len(data)}


# ------------------------------------------------------------------------------ locks, stacks

# SQLite's WAL locks are POSIX byte locks on DB-shm: 120 = WAL write lock (held from BEGIN IMMEDIATE
# to COMMIT/ROLLBACK), 121 = checkpointer (copying the WAL back into the database), 122 = recovery,
# 123-127 = reader slots, 128 = "DMS" (connection open).
SHM_WRITE, SHM_CKPT, SHM_RECOVER = 120, 121, 122


def held_shm_locks(pid, db):
    """{byte offset: 'READ'|'WRITE'} of the POSIX locks `pid` holds on DB-shm, from /proc/locks."""
    try:
        ino = os.stat(db + "-shm").st_ino
    except FileNotFoundError:
        return {}
    out = {}
    with open("/proc/locks") as f:
        for line in f:
            parts = line.split()
            if "->" in parts:  # a blocked waiter
                continue
            if len(parts) < 8 or parts[1] != "POSIX":
                continue
            kind, lpid, dev_ino, start, end = parts[3], parts[4], parts[5], parts[6], parts[7]
            if int(lpid) != pid or int(dev_ino.split(":")[-1]) != ino:
                continue
            last = int(end) if end != "EOF" else int(start)
            for b in range(int(start), last + 1):
                out[b] = kind
    return out


def stop_process(pid, timeout=5.0):
    """SIGSTOP and wait until every thread is stopped (the moment a following SIGKILL lands)."""
    os.kill(pid, signal.SIGSTOP)
    deadline = time.time() + timeout
    while time.time() < deadline:
        try:
            states = []
            for tid in os.listdir(f"/proc/{pid}/task"):
                with open(f"/proc/{pid}/task/{tid}/stat") as f:
                    states.append(f.read().rsplit(")", 1)[1].split()[0])
        except (FileNotFoundError, ProcessLookupError):
            return False
        if all(s in "Tt" or s in "ZX" for s in states):
            return True
        time.sleep(0.001)
    return False


def have_gdb():
    from shutil import which
    return which("gdb") is not None and os.environ.get("FAULTS_NO_GDB", "") == ""


def gdb_can_attach():
    """gdb can attach to a process of ours (ptrace may be forbidden, e.g. in a container)."""
    victim = subprocess.Popen(["sleep", "30"])
    try:
        g = subprocess.run(["gdb", "-nx", "-batch", "-p", str(victim.pid), "-ex", "detach"],
                           capture_output=True, text=True, timeout=60)
        out = g.stdout + g.stderr
        return g.returncode == 0 and "ptrace" not in out and "Operation not permitted" not in out
    except (OSError, subprocess.TimeoutExpired):
        return False
    finally:
        victim.kill()
        victim.wait()


def where_is_writer(pid, kill=True, timeout=30):
    """With gdb: which Store operation (if any) the (stopped) process is inside, from the
    backtraces of all its threads: 'finish', 'save_checkpoint', 'claim', 'release', 'set_progress',
    'requeue', 'register', 'open', 'fail', 'latest_checkpoint' or '' (none). With kill, gdb then
    kills it (SIGKILL) while it is still stopped under ptrace, so the kill lands exactly there."""
    cmd = ["gdb", "-nx", "-batch", "-p", str(pid), "-ex", "set pagination off", "-ex", "thread apply all bt 80"]
    if kill:
        cmd += ["-ex", "kill"]
    try:
        p = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    except (subprocess.TimeoutExpired, FileNotFoundError):
        return "?"
    text = p.stdout
    for name, tag in (("Store::finish", "finish"), ("Store::save_checkpoint", "save_checkpoint"),
                      ("Store::claim", "claim"), ("Store::release", "release"),
                      ("Store::set_progress", "set_progress"), ("Store::requeue", "requeue"),
                      ("Store::register_campaign", "register"), ("apply_migrations", "open"),
                      ("Store::open", "open"), ("Store::fail", "fail"),
                      ("Store::latest_checkpoint", "latest_checkpoint")):
        if name in text:
            return tag
    return ""


def describe_exit(rc):
    if rc is None:
        return "running"
    if rc < 0:
        try:
            return f"killed by {signal.Signals(-rc).name}"
        except ValueError:
            return f"signal {-rc}"
    return f"exit {rc}"


def here():
    return os.path.dirname(os.path.abspath(__file__))


def die(msg):
    print(f"error: {msg}", file=sys.stderr, flush=True)
    sys.exit(2)
