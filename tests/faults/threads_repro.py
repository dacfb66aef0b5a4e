#!/usr/bin/env python3
"""Reproducibility across thread counts and sessions (see docs/faults.md): one campaign run
  A. on 1 thread, uninterrupted;
  B. on 2 threads, uninterrupted;
  C. on 3 threads (more engines than cores), uninterrupted;
  D. in pieces: `run --max-runs 3` on 2 threads, then `resume` on 1 thread stopped with Ctrl-C,
     `resume` on 2 threads with checkpoints every 0.05 s stopped with Ctrl-C, `resume` on 2 threads
     killed with SIGKILL, and a last `resume` to the end; each signal sent once the session is
     inside a run, and required to have landed there (interrupt_mid_run);
must give bit-identical results, series and maps (B, C, D compared with A through `pipeflow query`
and bitwise through sqlite3). Kills at many more moments: kill_resume.py.

Every run here is threaded inside once fewer runs are left than threads (PIPEFLOW_THREAD_MIN_GRAINS
= 0: these runs are far below the size at which threads pay), so the tails of B, C and D step on
2 or 3 threads, and D's resumes continue runs at other thread counts than their checkpoints had.

usage: threads_repro.py PIPEFLOW_BIN [SEEDS]   (the campaign has 6 x SEEDS runs; default 2)"""

import os
import shutil
import signal
import sqlite3
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import faultlib as fl  # noqa: E402


def checkpoint_keys(db):
    """{(run_id, step)} of the checkpoints in db, and {run_id: state}."""
    con = fl.connect_ro(db)
    try:
        keys = set(con.execute("SELECT run_id, step FROM checkpoints").fetchall())
        states = dict(con.execute("SELECT run_id, state FROM runs").fetchall())
    finally:
        con.close()
    return keys, states


def interrupt_mid_run(t, b, db, threads, every, how, periodic):
    """One session of D: `resume` on `threads` threads, stopped with Ctrl-C (how = "int") or SIGKILL
    ("kill") once it is inside a run, and required to have been stopped there: the signal must land
    while the process runs and holds a run `running` (with `periodic`, once this session has also
    checkpointed that run), the exit must be 130 or SIGKILL (never 0: a session that ends by
    itself makes D a chain of uninterrupted runs), and afterwards a run not done must hold a
    checkpoint this session wrote (Ctrl-C checkpoints and releases its runs; a SIGKILL leaves its
    run `running` with the session's last periodic checkpoint), so that the next session continues
    it from there on other threads."""
    label = f"D: resume on {threads} thread(s) stopped by {'Ctrl-C' if how == 'int' else 'SIGKILL'}"
    before, _ = checkpoint_keys(db)
    proc = subprocess.Popen([b, "resume", "--db", db, "--threads", threads, "--checkpoint-every", every],
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    def under_way():
        try:
            keys, states = checkpoint_keys(db)
        except sqlite3.Error:  # the runner is creating or recovering the file
            return False
        running = {r for r, s in states.items() if s == "running"}
        return bool(running) and (not periodic or any(r in running for r, _ in keys - before))

    # Seen under way, the session is frozen (SIGSTOP) and looked at again, so that the signal lands
    # where the second look was made: a run that ends between a look and the signal (a loaded
    # machine) makes the session go on to the next look, not a kill that landed between runs.
    inside = False
    deadline = time.time() + 120
    while not inside and proc.poll() is None and time.time() < deadline:
        time.sleep(0.02)
        if not under_way():
            continue
        proc.send_signal(signal.SIGSTOP)
        inside = under_way()
        if not inside:
            proc.send_signal(signal.SIGCONT)
    alive = proc.poll() is None
    if alive:
        proc.send_signal(signal.SIGINT if how == "int" else signal.SIGKILL)
        proc.send_signal(signal.SIGCONT)
    _, err = proc.communicate(timeout=120)
    want = 130 if how == "int" else -signal.SIGKILL
    t.check(alive, f"{label}: the session ended by itself ({fl.describe_exit(proc.returncode)}) before its "
                   f"signal: {err[-300:]}")
    t.check(not alive or inside, f"{label}: no run was under way in the session within the deadline")
    t.check(proc.returncode == want, f"{label}: {fl.describe_exit(proc.returncode)}, expected "
                                     f"{fl.describe_exit(want)}: {err[-300:]}")
    keys, states = checkpoint_keys(db)
    fresh = {r for r, _ in keys - before if states.get(r) != "done"}
    left = {r for r in fresh if states.get(r) == ("pending" if how == "int" else "running")}
    t.check(left, f"{label}: no run left {'pending' if how == 'int' else 'running'} with a checkpoint of this "
                  f"session (new checkpoints of runs not done: {len(fresh)}; states "
                  f"{sorted(set(states.values()))})")
    fl.log(f"{label}: {len(left)} run(s) left with this session's checkpoint, "
           f"{sum(1 for s in states.values() if s == 'done')} of {len(states)} done")


def main():
    if len(sys.argv) < 2 or sys.argv[1] in ("-h", "--help"):
        print(__doc__)
        return 2
    b = os.path.abspath(sys.argv[1])
    os.environ["PIPEFLOW_THREAD_MIN_GRAINS"] = "0"
    seeds = int(sys.argv[2]) if len(sys.argv) > 2 else 2
    tmp = tempfile.mkdtemp(prefix="pf-threads-")
    t = fl.Tally()
    t0 = time.time()
    try:
        spec = fl.write_spec(os.path.join(tmp, "spec.json"), fl.campaign_spec("faults-threads", range(1, seeds + 1)))
        total = 6 * seeds
        dbs = {}
        for label, threads in (("A", 1), ("B", 2), ("C", 3)):
            db = dbs[label] = os.path.join(tmp, f"{label}.sqlite")
            s = time.time()
            p = fl.run(b, "run", spec, "--db", db, "--threads", threads)
            t.check(p.returncode == 0, f"{label}: run on {threads} threads: exit {p.returncode}: {p.stderr[-300:]}")
            fl.log(f"{label}: {total} runs on {threads} thread(s): {time.time() - s:.1f} s")

        db = dbs["D"] = os.path.join(tmp, "D.sqlite")
        s = time.time()
        p = fl.run(b, "run", spec, "--db", db, "--threads", "2", "--max-runs", "3")
        t.check(p.returncode == 0, f"D: run --max-runs 3: exit {p.returncode}: {p.stderr[-300:]}")
        # (threads, checkpoint cadence [s], signal, wait for a periodic checkpoint before it)
        sessions = [("1", "60", "int", False), ("2", "0.05", "int", True), ("2", "0.05", "kill", True)]
        for threads, every, how, periodic in sessions:
            interrupt_mid_run(t, b, db, threads, every, how, periodic)
        p = fl.run(b, "resume", "--db", db, "--threads", "2")
        t.check(p.returncode == 0, f"D: last resume: exit {p.returncode}: {p.stderr[-300:]}")
        con = fl.connect_ro(db)
        done, attempts = con.execute("SELECT sum(state = 'done'), max(attempts) FROM runs").fetchone()
        con.close()
        t.check(done == total, f"D: {done} of {total} runs done")
        fl.log(f"D: in 5 sessions (1 or 2 threads, Ctrl-C twice, SIGKILL once): {time.time() - s:.1f} s, "
               f"max attempts {attempts}")

        for label in ("B", "C", "D"):
            problems, _ = fl.check_invariants(dbs[label], dbs["A"])
            t.check(not problems, f"{label}: {problems}")
            same = fl.compare_results(t, b, dbs["A"], dbs[label], f"{label} against A")
            fl.log(f"{label} against A (1 thread, uninterrupted): {'bit-identical' if same else 'DIFFERENT'}")
        fl.log(f"threads_repro: {time.time() - t0:.1f} s")
        return t.finish()
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
