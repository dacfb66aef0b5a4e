#!/usr/bin/env python3
"""Reproducibility across thread counts and sessions (see docs/faults.md): one campaign run
  A. on 1 thread, uninterrupted;
  B. on 2 threads, uninterrupted;
  C. on 3 threads (more engines than cores), uninterrupted;
  D. in pieces: `run --max-runs 3` on 2 threads, then `resume` on 1 thread stopped with Ctrl-C,
     `resume` on 2 threads with checkpoints every 0.05 s stopped with Ctrl-C, `resume` on 2 threads
     killed with SIGKILL, and a last `resume` to the end;
must give bit-identical results, series and maps (B, C, D compared with A through `pipeflow query`
and bitwise through sqlite3). Kills at many more moments: kill_resume.py.

Every run here is threaded inside once fewer runs are left than threads (PIPEFLOW_THREAD_MIN_GRAINS
= 0: these runs are far below the size at which threads pay), so the tails of B, C and D step on
2 or 3 threads, and D's resumes continue runs at other thread counts than their checkpoints had.

usage: threads_repro.py PIPEFLOW_BIN [SEEDS]   (the campaign has 6 x SEEDS runs; default 2)"""

import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import faultlib as fl  # noqa: E402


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
        sessions = [("1", "60", "int"), ("2", "0.05", "int"), ("2", "0.05", "kill")]
        for threads, every, how in sessions:
            proc = subprocess.Popen([b, "resume", "--db", db, "--threads", threads, "--checkpoint-every", every],
                                    stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
            time.sleep(1.0)
            proc.send_signal(signal.SIGINT if how == "int" else signal.SIGKILL)
            _, err = proc.communicate(timeout=120)
            want = (130, 0) if how == "int" else (-signal.SIGKILL, 0)
            t.check(proc.returncode in want, f"D: resume on {threads} threads stopped by {how}: "
                                             f"{fl.describe_exit(proc.returncode)}: {err[-300:]}")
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
