#!/usr/bin/env python3
"""Fault scenarios of the campaign runner and its results file (see docs/faults.md):

  disk-full           the results file's file system fills up during a campaign (a small tmpfs
                      with a ballast file; needs root, else skipped): the run fails with a clear
                      error and a non-zero exit, the file stays intact, and after space is freed
                      `resume` completes with results identical to an uninterrupted run
  disk-full-rlimit    the same with a file-size limit (RLIMIT_FSIZE) instead of a full file system
                      (any user; the writes fail with EFBIG)
  read-only           a results file that cannot be written (chmod 444, as an unprivileged user;
                      as root through setpriv, else skipped): `run`/`resume` refuse with a clear
                      message and do not modify the file; `status`/`query` still work
  read-only-mount     the same on a read-only mount, closed cleanly and with the -wal/-shm of a
                      killed campaign (needs root, else skipped)
  two-runners         a second `run`/`resume` on a database in use refuses (flock on DB.lock),
                      also through another spelling of the path or a symbolic link; after the first
                      is killed the lock is free at once
  corrupt-checkpoint  Ctrl-C leaves checkpoints; the newest (or every) checkpoint of a run is
                      corrupted with python's sqlite3 (bad CRC; or garbage / truncated with a valid
                      CRC): `resume` warns, falls back to the older checkpoint or restarts, and ends
                      identical to an uninterrupted run

usage: faults.py PIPEFLOW_BIN [SCENARIO ...]   (default: all; prints `N passed, M failed`)
Exit status: 1 if a check failed; else 77 (ctest's SKIP_RETURN_CODE) if a scenario could not run
here (one `SKIPPED: scenario: reason` line each); else 0."""

import hashlib
import os
import random
import resource
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import zlib

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import faultlib as fl  # noqa: E402

IS_ROOT = os.geteuid() == 0
SKIP_EXIT = 77  # ctest SKIP_RETURN_CODE (tests/CMakeLists.txt)


class Skip(Exception):
    """A scenario that cannot run on this machine (no root, no setpriv, a mount that fails)."""


def sha256(path):
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


def mount_tmpfs(path, size):
    """Mounts a tmpfs of `size` at path (root only); True on success."""
    if not IS_ROOT:
        return False
    os.makedirs(path, exist_ok=True)
    p = subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", path], capture_output=True, text=True)
    return p.returncode == 0


def umount(path):
    subprocess.run(["umount", path], capture_output=True)


def remount(path, options):
    return subprocess.run(["mount", "-o", f"remount,{options}", path], capture_output=True, text=True).returncode == 0


def remove_db(db):
    for s in ("", "-wal", "-shm", ".lock", "-journal"):
        if os.path.exists(db + s):
            os.remove(db + s)


class Env:
    def __init__(self, binary, tmp):
        self.bin = binary
        self.tmp = tmp
        self.t = fl.Tally()
        # The small campaign of most scenarios: 4 short runs.
        self.spec = fl.write_spec(os.path.join(tmp, "small.json"),
                                  fl.campaign_spec("faults-small", (1, 2), fractions=(0.15, 0.25),
                                                   textures=[{"kind": "none"}]))
        self.ref = os.path.join(tmp, "small-ref.sqlite")
        p = fl.run(binary, "run", self.spec, "--db", self.ref, "--threads", "2")
        if p.returncode != 0:
            fl.die(f"reference run failed: {p.stderr}")

    def done_count(self, db):
        con = fl.connect_ro(db)
        n = con.execute("SELECT count(*) FROM runs WHERE state = 'done'").fetchone()[0]
        con.close()
        return n


# ------------------------------------------------------------------------------ disk full


def disk_full(e):
    """A tmpfs that fills up (root only)."""
    if not IS_ROOT:
        raise Skip("needs root to mount a small tmpfs (disk-full-rlimit runs the same checks with RLIMIT_FSIZE)")
    d = os.path.join(e.tmp, "full")
    os.makedirs(d, exist_ok=True)
    if not mount_tmpfs(d, "16M"):
        raise Skip("mount -t tmpfs failed")
    disk_full_checks(e, d, True)


def disk_full_rlimit(e):
    """A file-size limit instead of a full file system (any user)."""
    d = os.path.join(e.tmp, "full-rlimit")
    os.makedirs(d, exist_ok=True)
    disk_full_checks(e, d, False)


def disk_full_checks(e, d, use_tmpfs):
    t, b = e.t, e.bin
    limit = 300 * 1024
    try:
        db = os.path.join(d, "f.sqlite")
        preexec = None
        if use_tmpfs:
            st = os.statvfs(d)
            free = st.f_bavail * st.f_frsize
            with open(os.path.join(d, "ballast"), "wb") as f:
                f.write(b"\0" * (free - limit))  # leave `limit` bytes free
            how = f"tmpfs of 16 MB with {limit // 1024} KB free"
        else:
            # No mount: a file-size limit (RLIMIT_FSIZE; SIGXFSZ ignored, so writes fail with EFBIG).
            def preexec():
                signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
                resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))
            how = f"RLIMIT_FSIZE of {limit // 1024} KB"
        label = "disk-full" if use_tmpfs else "disk-full-rlimit"
        fl.log(f"{label}: {how}")

        # a) Full from the start: the database cannot even be created.
        if use_tmpfs:
            with open(os.path.join(d, "ballast2"), "wb") as f:
                try:
                    f.write(b"\0" * limit * 2)
                except OSError:
                    pass
            p = fl.run(b, "run", e.spec, "--db", db, "--threads", "2")
            t.check(p.returncode not in (0, 130) and p.returncode > 0,
                    f"disk-full at start: exit {p.returncode}, expected an error exit")
            t.check("disk is full" in p.stderr or "No space" in p.stderr,
                    f"disk-full at start: no clear message: {p.stderr.strip()[:300]}")
            fl.log(f"disk-full at start: exit {p.returncode}: {p.stderr.strip().splitlines()[-1:]}")
            os.remove(os.path.join(d, "ballast2"))
            remove_db(db)

        # b) Fills up during the campaign (frequent checkpoints make the WAL grow quickly).
        start = time.time()
        p = fl.run(b, "run", e.spec, "--db", db, "--threads", "2", "--checkpoint-every", "0.02", preexec=preexec)
        took = time.time() - start
        lines = p.stderr.strip().splitlines()
        full_lines = [line for line in lines if "disk is full" in line or "disk I/O error" in line]
        t.check(p.returncode > 0 and p.returncode != 130, f"disk-full: exit {p.returncode}, expected an error exit")
        t.check(full_lines, f"disk-full: no 'database or disk is full' message: {p.stderr[-400:]}")
        fl.log(f"disk-full during the run: exit {p.returncode} after {took:.1f} s, {len(lines)} lines on stderr, "
               f"{len(full_lines)} name the full disk; last: {lines[-1:]}")
        problems, snap = fl.check_invariants(db, e.ref, allow_failed=True)
        t.check(not problems, f"disk-full: results file after the failure: {problems}")
        st = fl.run(b, "status", "--db", db)
        t.check(st.returncode == 0, f"disk-full: status on the full disk: {st.stderr.strip()}")
        failed = [r for r, s in snap.items() if s[0] == "failed"]
        fl.log(f"disk-full: states after the failure: "
               f"{ {s: sum(1 for x in snap.values() if x[0] == s) for s in ('pending', 'running', 'done', 'failed')} }")
        t.check(not failed, f"disk-full: {len(failed)} runs marked failed (an attempt used up) because the disk "
                            f"was full: the runs were not at fault")

        # c) Space freed: resume completes, identical results.
        if use_tmpfs:
            os.remove(os.path.join(d, "ballast"))
        p = fl.run(b, "resume", "--db", db, "--threads", "2", "--checkpoint-every", "0.02")
        t.check(p.returncode == 0, f"disk-full: resume after freeing space: exit {p.returncode}: {p.stderr[-300:]}")
        problems, snap = fl.check_invariants(db, e.ref)
        t.check(not problems, f"disk-full: after the resume: {problems}")
        t.check(e.done_count(db) == 4, f"disk-full: {e.done_count(db)} of 4 runs done after the resume")
        fl.compare_results(t, b, e.ref, db, "disk-full, resumed")
    finally:
        if use_tmpfs:
            umount(d)


# ------------------------------------------------------------------------------ read-only


def partly_done_db(e, db):
    """A results file of the small campaign with 2 of its 4 runs done, closed cleanly."""
    remove_db(db)
    p = fl.run(e.bin, "run", e.spec, "--db", db, "--threads", "2", "--max-runs", "2")
    if p.returncode != 0:
        fl.die(f"could not prepare {db}: {p.stderr}")


def read_only_checks(e, label, db, runner_prefix=(), reader_prefix=()):
    """run/resume must fail clearly without touching the file; status/query must work."""
    t, b = e.t, e.bin
    before = sha256(db)
    mtime = os.stat(db).st_mtime_ns
    for args in (("run", e.spec, "--db", db, "--threads", "2"), ("resume", "--db", db, "--threads", "2")):
        p = subprocess.run([*runner_prefix, b, *args], capture_output=True, text=True, timeout=120)
        msg = p.stderr.strip()
        clear = any(w in msg.lower() for w in ("read-only", "readonly", "read only"))
        t.check(p.returncode not in (0, 130) and p.returncode > 0,
                f"{label}: `{args[0]}` exit {p.returncode}, expected an error exit")
        t.check(clear, f"{label}: `{args[0]}` message does not say the file is read-only: {msg[:300]}")
        t.check("runs to do" not in msg, f"{label}: `{args[0]}` started running before failing: {msg[:300]}")
        fl.log(f"{label}: `{args[0]}`: exit {p.returncode}: {msg.splitlines()[-1][:200] if msg else ''}")
    t.check(sha256(db) == before and os.stat(db).st_mtime_ns == mtime, f"{label}: the file was modified")
    p = subprocess.run([*reader_prefix, b, "status", "--db", db, "--json"], capture_output=True, text=True)
    t.check(p.returncode == 0 and '"done": 2' in p.stdout,
            f"{label}: status: exit {p.returncode}: {(p.stderr or p.stdout).strip()[:300]}")
    p = subprocess.run([*reader_prefix, b, "query", "--db", db, "--format", "csv"], capture_output=True, text=True)
    t.check(p.returncode == 0 and p.stdout.count("\n") == 5,
            f"{label}: query: exit {p.returncode}: {(p.stderr or p.stdout).strip()[:300]}")
    p = subprocess.run([*reader_prefix, b, "query", "--db", db, "--sql", "PRAGMA integrity_check", "--format", "csv"],
                       capture_output=True, text=True)
    t.check(p.returncode == 0 and p.stdout.split()[-1:] == ["ok"], f"{label}: integrity_check: {p.stdout} {p.stderr}")
    t.check(sha256(db) == before, f"{label}: status/query modified the file")


def read_only(e):
    # chmod 444: as an unprivileged user (root ignores file modes).
    d = os.path.join(e.tmp, "ro-mode")
    os.makedirs(d, exist_ok=True)
    db = os.path.join(d, "r.sqlite")
    partly_done_db(e, db)
    prefix = ()
    if IS_ROOT:
        if shutil.which("setpriv"):
            import pwd
            nobody = pwd.getpwnam("nobody")
            for path in [d] + [os.path.join(d, f) for f in os.listdir(d)]:
                os.chown(path, nobody.pw_uid, nobody.pw_gid)
            os.chmod(e.tmp, 0o755)
            os.chmod(e.spec, 0o644)
            prefix = ("setpriv", f"--reuid={nobody.pw_uid}", f"--regid={nobody.pw_gid}", "--clear-groups")
        else:
            raise Skip("root ignores file modes, and setpriv (to run as nobody) is missing")
    os.chmod(db, 0o444)
    read_only_checks(e, "chmod 444", db, prefix, prefix)


def read_only_mount(e):
    t = e.t
    # A read-only mount (root): the file as left by a clean close (no -wal, no -shm) ...
    if not IS_ROOT:
        raise Skip("needs root to mount and remount a tmpfs read-only")
    m = os.path.join(e.tmp, "ro-mount")
    if not mount_tmpfs(m, "16M"):
        raise Skip("mount -t tmpfs failed")
    try:
        db = os.path.join(m, "r.sqlite")
        partly_done_db(e, db)
        t.check(not os.path.exists(db + "-wal"), "read-only mount: -wal left after a clean close")
        if t.check(remount(m, "ro"), "read-only mount: remount,ro failed"):
            read_only_checks(e, "read-only mount", db)
        # ... and a file copied with its -wal and -shm while a campaign was running (killed).
        remount(m, "rw")
        remove_db(db)
        proc = subprocess.Popen([e.bin, "run", e.spec, "--db", db, "--threads", "2", "--checkpoint-every", "0.05"],
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        deadline = time.time() + 60
        while time.time() < deadline and proc.poll() is None:
            time.sleep(0.1)
            try:
                if e.done_count(db) >= 2:
                    break
            except Exception:
                pass
        alive = proc.poll() is None
        proc.kill()
        proc.wait()
        wal = fl.wal_state(db)
        fl.log(f"read-only mount with -wal/-shm of a killed run: WAL {wal}")
        # The premise of this half: the campaign was killed mid-way and left its -wal (with
        # frames) and -shm, not closed cleanly (which removes both: the first half's case).
        t.check(alive, f"read-only mount: the campaign ended ({fl.describe_exit(proc.returncode)}) before the kill")
        t.check(wal is not None and wal["frames"] > 0 and os.path.exists(db + "-shm"),
                f"read-only mount: the kill left no -wal with frames and -shm (WAL {wal}, "
                f"-shm {'present' if os.path.exists(db + '-shm') else 'absent'})")
        if t.check(remount(m, "ro"), "read-only mount: remount,ro failed"):
            before = sha256(db)
            p = fl.run(e.bin, "status", "--db", db, "--json")
            t.check(p.returncode == 0 and '"done": ' in p.stdout,
                    f"read-only mount (with -wal): status: exit {p.returncode}: {(p.stderr or p.stdout)[:300]}")
            p = fl.run(e.bin, "run", e.spec, "--db", db)
            t.check(p.returncode > 0 and p.returncode != 130, f"read-only mount (with -wal): run exit {p.returncode}")
            t.check(sha256(db) == before, "read-only mount (with -wal): the file was modified")
    finally:
        umount(m)


# ------------------------------------------------------------------------------ two runners


def two_runners(e):
    t, b = e.t, e.bin
    d = os.path.join(e.tmp, "two")
    os.makedirs(d, exist_ok=True)
    # Its own campaign, longer than the small one: the first runner must outlive five refused
    # starts (about 0.4 s), and the small campaign on one thread now lasts about a second.
    spec = fl.write_spec(os.path.join(d, "spec.json"),
                         fl.campaign_spec("faults-two", (1, 2), fractions=(0.15, 0.25), duration=0.3,
                                          textures=[{"kind": "none"}]))
    ref = os.path.join(d, "ref.sqlite")
    p = fl.run(b, "run", spec, "--db", ref, "--threads", "2")
    if not t.check(p.returncode == 0, f"two-runners: reference run failed: {p.stderr}"):
        return
    db = os.path.join(d, "a.sqlite")
    a = subprocess.Popen([b, "run", spec, "--db", db, "--threads", "1", "--checkpoint-every", "0.1"],
                         stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 30
    while time.time() < deadline:
        time.sleep(0.05)
        try:
            con = fl.connect_ro(db)
            n = con.execute("SELECT count(*) FROM runs WHERE state = 'running'").fetchone()[0]
            con.close()
            if n:
                break
        except Exception:
            pass
    t.check(a.poll() is None, "two-runners: the first runner ended too early")
    link = os.path.join(d, "alias.sqlite")
    os.symlink("a.sqlite", link)
    spellings = [("run", "the same path", db), ("resume", "the same path", db),
                 ("run", "another spelling", os.path.join(d, "..", "two", ".", "a.sqlite")),
                 ("resume", "a relative path", os.path.relpath(db)),
                 ("resume", "a symbolic link", link)]
    for cmd, how, path in spellings:
        args = [cmd, spec, "--db", path] if cmd == "run" else [cmd, "--db", path]
        second = subprocess.Popen([b, *args, "--threads", "1"], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                                  text=True)
        try:
            _, err = second.communicate(timeout=10)
        except subprocess.TimeoutExpired:  # it is running the campaign too: stop it
            second.kill()
            _, err = second.communicate()
        refused = second.returncode == 1 and "another pipeflow process" in err and f"pid {a.pid}" in err
        t.check(refused and "runs to do" not in err,
                f"two-runners: a second `{cmd}` through {how} ({path}) was not refused: "
                f"{fl.describe_exit(second.returncode)}: {err.strip()[-300:]}")
        if refused:
            fl.log(f"two-runners: second `{cmd}` through {how}: refused, exit 1: {err.strip().splitlines()[-1][:150]}")
    for args in (("status", "--db", db), ("query", "--db", db, "--format", "csv")):
        p = fl.run(b, *args)
        t.check(p.returncode == 0, f"two-runners: `{args[0]}` while a runner works: {p.stderr.strip()}")
    # The first runner dies: its lock goes with it (the lock file still names its pid). It must
    # still be running here, or the lock's release by a kill is not what the resume below shows.
    alive = a.poll() is None
    t.check(alive, f"two-runners: the first runner ended ({fl.describe_exit(a.returncode)}) before the kill")
    a.kill()
    a.wait()
    with open(db + ".lock") as f:
        stale = f.read().strip()
    start = time.time()
    p = fl.run(b, "resume", "--db", db, "--threads", "2")
    t.check(p.returncode == 0, f"two-runners: resume after the first runner was killed: exit {p.returncode}: "
                               f"{p.stderr.strip()[-300:]}")
    fl.log(f"two-runners: first runner {'killed mid-campaign' if alive else 'had already ended'} (lock file says "
           f"pid {stale}); resume: exit {p.returncode} in {time.time() - start:.1f} s: "
           f"{p.stderr.strip().splitlines()[0][:100]}")
    problems, _ = fl.check_invariants(db, ref)
    t.check(not problems, f"two-runners: {problems}")
    fl.compare_results(t, b, ref, db, "two-runners")


# ------------------------------------------------------------------------------ corrupt checkpoints


def checkpoints(db):
    con = fl.connect_ro(db)
    rows = con.execute("SELECT id, run_id, step, checksum, length(data) FROM checkpoints ORDER BY run_id, id").fetchall()
    con.close()
    by_run = {}
    for i, r, s, c, n in rows:
        by_run.setdefault(r, []).append((i, s, c, n))
    return by_run


def interrupted_db(e, db, spec):
    """Runs the 2-run campaign `spec` until both runs have two checkpoints, then Ctrl-C. A run lasts
    about 1.5 s of wall time and checkpoints every 0.05 s, so the window in which both runs hold two
    checkpoints and neither has finished is over a second long (with 0.12 s runs and 0.1 s between
    checkpoints it was a few tens of ms once the engine got faster, and CI missed it)."""
    remove_db(db)
    proc = subprocess.Popen([e.bin, "run", spec, "--db", db, "--threads", "2", "--checkpoint-every", "0.05"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 60
    while time.time() < deadline and proc.poll() is None:
        time.sleep(0.02)
        try:
            ck = checkpoints(db)
            if len(ck) == 2 and all(len(v) == 2 for v in ck.values()):
                break
        except Exception:
            pass
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    return proc.returncode, err


def corrupt(db, cid, how):
    """Corrupts checkpoint row `cid` with python's sqlite3 (the runner is stopped)."""
    import sqlite3
    con = sqlite3.connect(db)
    (data,) = con.execute("SELECT data FROM checkpoints WHERE id = ?", (cid,)).fetchone()
    data = bytearray(data)
    if how == "flip":  # one byte changed, checksum left: the CRC-32 no longer matches
        data[len(data) // 2] ^= 0x5A
        con.execute("UPDATE checkpoints SET data = ? WHERE id = ?", (bytes(data), cid))
    elif how == "garbage":  # random bytes with a matching CRC-32: only the engine's own checks can tell
        rnd = random.Random(cid).randbytes(len(data))
        con.execute("UPDATE checkpoints SET data = ?, checksum = ? WHERE id = ?", (rnd, zlib.crc32(rnd), cid))
    elif how == "truncate":  # the first half, with a matching CRC-32
        half = bytes(data[: len(data) // 2])
        con.execute("UPDATE checkpoints SET data = ?, checksum = ? WHERE id = ?", (half, zlib.crc32(half), cid))
    con.commit()
    con.close()


def corrupt_checkpoint(e):
    t, b = e.t, e.bin
    d = os.path.join(e.tmp, "corrupt")
    os.makedirs(d, exist_ok=True)
    spec = fl.write_spec(os.path.join(d, "spec.json"),
                         fl.campaign_spec("faults-ckpt", (1,), fractions=(0.25, 0.35), duration=0.4,
                                          textures=[{"kind": "none"}]))
    ref = os.path.join(d, "ref.sqlite")
    p = fl.run(b, "run", spec, "--db", ref, "--threads", "2")
    if not t.check(p.returncode == 0, f"corrupt-checkpoint: reference run failed: {p.stderr}"):
        return
    rounds = [("bad CRC on the newest of A; bad CRC on both of B", {"A": [("newest", "flip")],
                                                                   "B": [("newest", "flip"), ("older", "flip")]}),
              ("garbage with a valid CRC on the newest of A; truncated with a valid CRC on the newest of B",
               {"A": [("newest", "garbage")], "B": [("newest", "truncate")]})]
    for k, (label, plan) in enumerate(rounds, 1):
        db = os.path.join(d, f"c{k}.sqlite")
        rc, err = interrupted_db(e, db, spec)
        ck = checkpoints(db)
        ok = t.check(rc == 130 and len(ck) == 2 and all(len(v) == 2 for v in ck.values()),
                     f"corrupt-checkpoint {k}: Ctrl-C left {ck} (exit {rc}): {err[-300:]}")
        if not ok:
            continue
        runs = sorted(ck)
        expect = {}
        for name, actions in plan.items():
            rid = runs[0] if name == "A" else runs[1]
            rows = ck[rid]  # ordered by id: [older, newest]
            for which, how in actions:
                cid, step = (rows[-1][0], rows[-1][1]) if which == "newest" else (rows[0][0], rows[0][1])
                corrupt(db, cid, how)
            expect[rid] = (actions, rows[0][1], rows[-1][1])
        p = fl.run(b, "resume", "--db", db, "--threads", "2")
        t.check(p.returncode == 0, f"corrupt-checkpoint {k}: resume exit {p.returncode}: {p.stderr[-400:]}")
        warnings = [line for line in p.stderr.splitlines() if "warning" in line]
        for rid, (actions, older, newest) in expect.items():
            mine = " ".join(w for w in warnings if rid in w)
            hows = [h for _, h in actions]
            if hows == ["flip"]:
                want = [f"at step {newest} is corrupt", f"using the checkpoint at step {older}"]
            elif hows == ["flip", "flip"]:
                want = [f"at step {newest} is corrupt", f"at step {older} is corrupt", "no valid checkpoint left"]
            else:
                want = ["checkpoint unusable"]
            t.check(all(w in mine for w in want),
                    f"corrupt-checkpoint {k} ({hows}): run {rid}: expected warnings {want}, got: {mine[:400]}")
            fl.log(f"corrupt-checkpoint {k}: run {rid} ({'+'.join(hows)}): {mine[:240] or '(no warning)'}")
        problems, _ = fl.check_invariants(db, ref)
        t.check(not problems, f"corrupt-checkpoint {k}: {problems}")
        fl.compare_results(t, b, ref, db, f"corrupt-checkpoint {k} ({label})")


SCENARIOS = {"disk-full": disk_full, "disk-full-rlimit": disk_full_rlimit, "read-only": read_only,
             "read-only-mount": read_only_mount, "two-runners": two_runners,
             "corrupt-checkpoint": corrupt_checkpoint}


def main():
    if len(sys.argv) < 2 or sys.argv[1] in ("-h", "--help"):
        print(__doc__)
        return 2
    binary = os.path.abspath(sys.argv[1])
    names = sys.argv[2:] or list(SCENARIOS)
    for n in names:
        if n not in SCENARIOS:
            fl.die(f"unknown scenario {n}; one of {', '.join(SCENARIOS)}")
    tmp = tempfile.mkdtemp(prefix="pf-faults-")
    start = time.time()
    skipped = []
    try:
        e = Env(binary, tmp)
        for n in names:
            s = time.time()
            before = e.t.failed
            try:
                SCENARIOS[n](e)
            except Skip as why:
                skipped.append(n)
                fl.log(f"SKIPPED: {n}: {why}")
                continue
            fl.log(f"--- {n}: {'ok' if e.t.failed == before else 'FAILED'} in {time.time() - s:.1f} s")
        fl.log(f"faults: {time.time() - start:.1f} s")
        rc = e.t.finish()
        if rc == 0 and skipped:
            fl.log(f"{len(skipped)} of {len(names)} scenarios skipped: {', '.join(skipped)}")
            return SKIP_EXIT
        return rc
    finally:
        for m in ("full", "ro-mount"):
            umount(os.path.join(tmp, m))
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
