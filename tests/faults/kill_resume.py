#!/usr/bin/env python3
"""SIGKILL / resume stress test of the campaign runner (see docs/faults.md).

A campaign of many short runs is started with very frequent checkpoints and killed with SIGKILL
KILLS times at random moments, resuming after each kill; in addition, with gdb, a few kills land
at exact points of the store's write transactions (inside a checkpoint write and inside a result
commit: before COMMIT, with the WAL frames half written, and after the commit frame; and while
SQLite copies the WAL back into the database). After every kill the results file is checked
(integrity_check, states, no results without `done`, no orphaned checkpoints, no run written twice,
checkpoint CRCs, and the targeted transaction either complete or absent). At the end the campaign
is resumed to completion and compared bit for bit with an uninterrupted run.

Kills in a row that find the same run without a new checkpoint (a slow start on a loaded machine,
or the early kills) are, to the poison-run rule (docs/faults.md), deaths of a run that makes no
progress: at the third it is failed with "the process died 3 times ...". That is the rule working,
not a kill failing a run, so such runs are allowed (with that error and no other), counted, and
given new attempts by `resume --retry-failed` after the final resume; the comparison with the
uninterrupted run then includes them.

usage: kill_resume.py PIPEFLOW_BIN [KILLS] [--targeted N] [--require-gdb] [--seed S] [--keep DIR]
Prints `N passed, M failed`; exit status 0 if nothing failed, 1 if something did, and 77 (ctest's
SKIP_RETURN_CODE) with --require-gdb when gdb is missing or cannot attach to a process here."""

import argparse
import json
import os
import random
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import faultlib as fl  # noqa: E402

SKIP_EXIT = 77  # ctest SKIP_RETURN_CODE (tests/CMakeLists.txt)

# The targeted kill points, in the order they are used (cycled when --targeted exceeds 7).
TARGETS = [
    ("save_checkpoint", "before_commit"),
    ("finish", "before_commit"),
    ("save_checkpoint", "wal_write"),
    ("finish", "wal_write"),
    ("save_checkpoint", "wal_sync"),
    ("finish", "wal_sync"),
    ("", "db_write"),
]


POISON = "the process died "  # the poison-run rule's failure text (sweep/process_deaths.cpp)


def failed_runs(db):
    """[(run_id, error)] of the failed runs in db."""
    con = fl.connect_ro(db)
    try:
        return con.execute("SELECT run_id, coalesce(error, '') FROM runs WHERE state = 'failed'").fetchall()
    finally:
        con.close()


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("binary")
    ap.add_argument("kills", nargs="?", type=int, default=20, help="random SIGKILLs (default 20)")
    ap.add_argument("--targeted", type=int, default=None,
                    help="kills at exact transaction points with gdb (default 7 if gdb is installed, else 0)")
    ap.add_argument("--require-gdb", action="store_true",
                    help="the targeted kills are the point of this run: without a working gdb, exit 77 (skipped) "
                         "instead of leaving them out")
    ap.add_argument("--seed", type=int, default=None, help="random seed (default: from the clock; printed)")
    ap.add_argument("--keep", default=None, help="work in this folder and keep it")
    ap.add_argument("--checkpoint-every", type=float, default=0.05)
    a = ap.parse_args()

    binary = os.path.abspath(a.binary)
    seed = a.seed if a.seed is not None else int(time.time() * 1000) % 1000000
    rng = random.Random(seed)
    gdb = fl.have_gdb()
    why_not = "" if gdb else "gdb not installed (or FAULTS_NO_GDB set)"
    if gdb and not fl.gdb_can_attach():
        gdb, why_not = False, "gdb cannot attach to a process here (ptrace not permitted)"
    if a.require_gdb and not gdb:
        fl.log(f"SKIPPED: targeted kills: {why_not}")
        return SKIP_EXIT
    targeted = a.targeted if a.targeted is not None else (len(TARGETS) if gdb else 0)
    if targeted and not gdb:
        fl.log(f"note: {why_not}: no targeted kills")
        targeted = 0
    tmp = a.keep or tempfile.mkdtemp(prefix="pf-kill-")
    os.makedirs(tmp, exist_ok=True)
    t = fl.Tally()
    t0 = time.time()
    fl.log(f"kill_resume: {a.kills} random + {targeted} targeted kills, seed {seed}, folder {tmp}")

    # Enough short runs that kills land mid-work and commits are frequent: 3 x 2 x seeds runs.
    n_kills = a.kills + targeted + max(1, a.kills // 6) + max(2, a.kills // 5)
    seeds = max(4, -(-n_kills // 6))
    spec = fl.write_spec(os.path.join(tmp, "spec.json"), fl.campaign_spec("faults-kill", range(1, seeds + 1)))
    total = 6 * seeds
    ref, db = os.path.join(tmp, "ref.sqlite"), os.path.join(tmp, "kill.sqlite")
    logf = open(os.path.join(tmp, "kill.log"), "a")

    # 1. The uninterrupted reference (2 threads; the killed sessions alternate 2 and 1 threads).
    for f in (ref, db):
        for s in ("", "-wal", "-shm", ".lock"):
            if os.path.exists(f + s):
                os.remove(f + s)
    start = time.time()
    p = fl.run(binary, "run", spec, "--db", ref, "--threads", "2", timeout=1200)
    t_ref = time.time() - start
    if not t.check(p.returncode == 0, f"reference run failed: {p.stderr[-500:]}"):
        return t.finish()
    fl.log(f"reference: {total} runs in {t_ref:.1f} s on 2 threads")

    # 2. Kill phase. Delays are scaled so that all kills together cover about half the campaign.
    mean = min(3.0, max(0.35, 0.5 * t_ref / n_kills))
    plan = ["random"] * a.kills
    extra = ([TARGETS[i % len(TARGETS)] for i in range(targeted)] + ["sigint"] * max(1, a.kills // 6)
             + ["in-tx"] * max(2, a.kills // 5))
    for x in extra:  # spread the targeted and Ctrl-C kills over the random ones
        plan.insert(rng.randint(1, len(plan)) if plan else 0, x)
    records = []
    snap = None
    session = 0
    finished_early = False
    done_last = 0  # runs done at the last kill
    for what in plan:
        session += 1
        # The delays follow the work left: the kills still planned cover about half of it, so that
        # the campaign outlasts them whatever the machine's pace (with `mean` alone, a campaign of
        # 30 runs in 10 s finished before the 20th kill in about 1 run in 6 on a 2-core VM, 18 Dec).
        left = (total - done_last) / total
        m = min(mean, max(0.1, 0.5 * t_ref * left / (len(plan) - session + 1)))
        threads = 1 if session % 5 == 0 else 2
        args = ["run", spec, "--db", db] if session == 1 else ["resume", "--db", db]
        cmd = [binary, *args, "--threads", str(threads), "--checkpoint-every", str(a.checkpoint_every)]
        logf.write(f"\n=== session {session}: {what} {' '.join(cmd)}\n")
        logf.flush()
        proc = subprocess.Popen(cmd, stdout=logf, stderr=logf)
        rec = {"n": session, "kind": what if isinstance(what, str) else f"{what[0] or 'any'}:{what[1]}",
               "threads": threads}
        if what == "sigint":
            # Ctrl-C, then SIGKILL while the engines write their last checkpoint and release their runs.
            rec["kind"] = "sigint+kill"
            delay = rng.uniform(0.15, 2 * m)
            rec["delay"] = round(delay, 3)
            try:
                proc.wait(timeout=delay)
            except subprocess.TimeoutExpired:
                pass
            if proc.poll() is not None:
                finished_early = True
                rec["class"] = f"not killed: process ended by itself ({fl.describe_exit(proc.returncode)})"
                records.append(rec)
                break
            os.kill(proc.pid, signal.SIGINT)
            time.sleep(rng.uniform(0.0, 0.05))
            fl.stop_process(proc.pid)
            locks = fl.held_shm_locks(proc.pid, db)
            cls = "write-tx" if locks.get(fl.SHM_WRITE) == "WRITE" else "no-tx"
            if cls == "write-tx" and gdb:
                cls += f":{fl.where_is_writer(proc.pid) or 'other'}"
            rec["class"] = cls
            if proc.poll() is None:
                os.kill(proc.pid, signal.SIGKILL)
            proc.wait()
        elif what == "in-tx":
            # After a random delay, wait for the next write transaction (the WAL write lock held, seen
            # in /proc/locks), freeze the process while it still holds it, and kill it there.
            delay = rng.uniform(0.15, 2 * m)
            rec["delay"] = round(delay, 3)
            try:
                proc.wait(timeout=delay)
            except subprocess.TimeoutExpired:
                pass
            hit = False
            deadline = time.time() + 20
            while not hit and time.time() < deadline and proc.poll() is None:
                if fl.held_shm_locks(proc.pid, db).get(fl.SHM_WRITE) == "WRITE":
                    fl.stop_process(proc.pid)
                    hit = fl.held_shm_locks(proc.pid, db).get(fl.SHM_WRITE) == "WRITE"
                    if not hit:
                        os.kill(proc.pid, signal.SIGCONT)
                else:
                    time.sleep(0.0003)
            if proc.poll() is not None:
                finished_early = True
                rec["class"] = f"not killed: process ended by itself ({fl.describe_exit(proc.returncode)})"
                records.append(rec)
                break
            if not hit:
                fl.stop_process(proc.pid)
            rec["class"] = "write-tx" if hit else "no-tx"
            if hit and gdb:
                rec["class"] += f":{fl.where_is_writer(proc.pid) or 'other'}"
            os.kill(proc.pid, signal.SIGKILL)
            proc.wait()
        elif what == "random":
            # Mostly mid-work; every 7th kill very early (loading, opening, requeueing, claiming).
            delay = rng.uniform(0.0, 0.06) if session % 7 == 3 else rng.uniform(0.15, 2 * m)
            rec["delay"] = round(delay, 3)
            try:
                proc.wait(timeout=delay)
            except subprocess.TimeoutExpired:
                pass
            if proc.poll() is not None:
                finished_early = True
                rec["class"] = f"not killed: process ended by itself ({fl.describe_exit(proc.returncode)})"
                records.append(rec)
                break
            fl.stop_process(proc.pid)
            locks = fl.held_shm_locks(proc.pid, db)
            tx = locks.get(fl.SHM_WRITE) == "WRITE"
            ck = locks.get(fl.SHM_CKPT) == "WRITE"
            cls = "write-tx" if tx else ("wal-checkpoint" if ck else "no-tx")
            if (tx or ck) and gdb:
                op = fl.where_is_writer(proc.pid)
                cls += f":{op or 'other'}"
            rec["class"] = cls
            os.kill(proc.pid, signal.SIGKILL)
            proc.wait()
        else:
            func, point = what
            delay = rng.uniform(0.1, 0.5)
            rec["delay"] = round(delay, 3)
            try:
                proc.wait(timeout=delay)
            except subprocess.TimeoutExpired:
                pass
            if proc.poll() is not None:
                finished_early = True
                rec["class"] = f"not killed: process ended by itself ({fl.describe_exit(proc.returncode)})"
                records.append(rec)
                break
            out = os.path.join(tmp, f"gdb-{session}.json")
            env = dict(os.environ, FK_FUNC=func, FK_POINT=point, FK_OUT=out,
                       FK_K=str(rng.randint(2, 9) if point == "wal_write" else rng.randint(1, 6)))
            try:
                g = subprocess.run(["gdb", "-nx", "-batch", "-p", str(proc.pid), "-x",
                                    os.path.join(fl.here(), "gdb_kill.py")],
                                   capture_output=True, text=True, timeout=60, env=env)
                gout = g.stdout + g.stderr
            except subprocess.TimeoutExpired:
                gout = "timeout"
            if proc.poll() is None:
                os.kill(proc.pid, signal.SIGKILL)
            proc.wait()
            info = {}
            if os.path.exists(out):
                with open(out) as f:
                    info = json.load(f)
            rec["gdb"] = info
            if info.get("hit") and not info.get("missed"):
                rec["class"] = f"targeted:{func or 'any'}:{point}"
            else:
                rec["class"] = "targeted-missed"
                logf.write(f"gdb output: {gout[-2000:]}\n")
        rec["rc"] = fl.describe_exit(proc.returncode)
        if rec["kind"] == "sigint+kill" and proc.returncode == 130:
            rec["class"] = "stopped by Ctrl-C before the kill"  # fine, the runs were released
        else:
            t.check(proc.returncode == -signal.SIGKILL, f"kill {session}: process {rec['rc']}, expected SIGKILL")

        # Right after the kill, before anything opens the file: the WAL as recovery will see it.
        rec["wal"] = fl.wal_state(db)
        problems, snap = fl.check_invariants(db, ref, previous=snap, allow_failed=True)
        t.check(not problems, f"kill {session} ({rec['class']}): {problems}")
        other = [e for _, e in failed_runs(db) if not e.startswith(POISON)]
        t.check(not other, f"kill {session}: runs failed other than by the poison-run rule: {other[:3]}")
        st = fl.run(binary, "status", "--db", db, "--json")
        t.check(st.returncode == 0, f"kill {session}: status after the kill failed: {st.stderr.strip()}")
        rec["running"] = sum(1 for s in snap.values() if s[0] == "running")
        rec["done"] = sum(1 for s in snap.values() if s[0] == "done")
        done_last = rec["done"]
        rec["ckpt_runs"] = sum(1 for s in snap.values() if s[0] == "running" and s[2] > 0)
        # Targeted: the hit transaction is either complete (killed after its commit frame) or absent.
        info = rec.get("gdb") or {}
        if info.get("hit") and not info.get("missed"):
            rid = info.get("run_id")
            state = snap.get(rid, ("?",))[0] if rid else None
            if info["func"] == "finish":
                want = "done" if info["point"] == "wal_sync" else "running"
                t.check(state == want, f"kill {session} in finish ({info['point']}): run {rid} is {state}, "
                                       f"expected {want}")
                rec["expect"] = f"{rid} {state}"
            elif info["func"] == "save_checkpoint":
                con = fl.connect_ro(db)
                have = con.execute("SELECT count(*) FROM checkpoints WHERE run_id = ? AND step = ?",
                                   (rid, info["step"])).fetchone()[0]
                con.close()
                want = 1 if info["point"] == "wal_sync" else 0
                t.check(have == want, f"kill {session} in save_checkpoint ({info['point']}): checkpoint of "
                                      f"{rid} at step {info['step']}: {have} rows, expected {want}")
                rec["expect"] = f"{rid}@{info['step']} {'present' if have else 'absent'}"
        records.append(rec)

    # 3. Resume to completion.
    logf.write("\n=== final resume\n")
    logf.flush()
    start = time.time()
    fin = subprocess.run([binary, "resume", "--db", db, "--threads", "2", "--checkpoint-every",
                          str(a.checkpoint_every)], stdout=logf, stderr=logf, timeout=1200)
    t_final = time.time() - start
    poisoned = failed_runs(db)
    # exit 1 says a run is failed (this session's or an earlier one's); only with poison-rule failures
    t.check(fin.returncode in ((0, 1) if poisoned else (0,)), f"final resume: {fl.describe_exit(fin.returncode)}")
    t.check(all(e.startswith(POISON) for _, e in poisoned),
            f"runs failed other than by the poison-run rule: {[e for _, e in poisoned if not e.startswith(POISON)][:3]}")
    if poisoned:  # the rule's failures get new attempts, without kills they finish
        logf.write(f"\n=== resume --retry-failed ({len(poisoned)} runs failed by the poison-run rule)\n")
        logf.flush()
        fin = subprocess.run([binary, "resume", "--db", db, "--threads", "2", "--retry-failed"],
                             stdout=logf, stderr=logf, timeout=1200)
        t.check(fin.returncode == 0, f"resume --retry-failed: {fl.describe_exit(fin.returncode)}")
    problems, snap = fl.check_invariants(db, ref, previous=snap)
    t.check(not problems, f"after the final resume: {problems}")
    states = [s[0] for s in snap.values()]
    t.check(len(states) == total and all(s == "done" for s in states),
            f"not every run is done: {len(states)} runs, states {sorted(set(states))}")
    con = fl.connect_ro(db)
    nck = con.execute("SELECT count(*) FROM checkpoints").fetchone()[0]
    unfinished = con.execute("SELECT count(*) FROM runs WHERE finished_at IS NULL OR state <> 'done'").fetchone()[0]
    attempts = con.execute("SELECT max(attempts), sum(attempts) FROM runs").fetchone()
    con.close()
    t.check(nck == 0, f"{nck} orphaned checkpoint rows")
    t.check(unfinished == 0, f"{unfinished} runs without finished_at or not done")
    ic = fl.query_csv(binary, db, "PRAGMA integrity_check").split()
    t.check(ic[-1:] == ["ok"], f"PRAGMA integrity_check (pipeflow query): {ic}")
    fl.compare_results(t, binary, ref, db, "after kills and resumes")
    logf.close()
    with open(os.path.join(tmp, "kill.log")) as f:
        text = f.read()
    bad_line = re.compile(r"warning:|error:|run [0-9a-f]+ failed|could not")
    warnings = [line for line in text.splitlines() if bad_line.search(line) and POISON not in line]
    t.check(not warnings, f"warnings/failures in the runner's output: {warnings[:5]}")

    # 4. Report.
    killed = [r for r in records if r["class"].startswith(("write-tx", "wal-checkpoint", "no-tx", "targeted"))]
    sigint = sum(1 for r in records if r["kind"] == "sigint+kill")
    mid = [r for r in killed if r.get("running", 0) > 0 or r["class"].startswith(("targeted:", "write-tx:finish",
                                                                                 "write-tx:save_checkpoint"))]
    fl.log("\n  #  kind                           delay  thr  at the kill                             running  "
           "ckpt  done  WAL frames/torn  expectation")
    for r in records:
        w = r.get("wal") or {}
        fl.log(f"{r['n']:3d}  {r['kind']:<29s} {r.get('delay', 0):6.3f}  {r['threads']:3d}  {r['class']:<39s} "
               f"{r.get('running', '-'):>7}  {r.get('ckpt_runs', '-'):>4}  {r.get('done', '-'):>4}  "
               f"{str(w.get('frames', '-')) + '/' + str(w.get('torn', '-')):>15}  {r.get('expect', '')}")
    count = lambda p: sum(1 for r in killed if r["class"].startswith(p))  # noqa: E731
    fl.log(f"\nkills: {len(killed)} ({sum(1 for r in killed if r['kind'] == 'random')} random, "
           f"{sum(1 for r in killed if r['kind'] == 'in-tx')} waiting for a transaction, "
           f"{sum(1 for r in killed if r['kind'] == 'sigint+kill')} after Ctrl-C, "
           f"{count('targeted:')} targeted at a transaction point, {count('targeted-missed')} targeted but missed); "
           f"mid-run (some run running or inside a run's transaction): {len(mid)}")
    for kinds, label in ((("random",), "random kills"), (("in-tx",), "kills waiting for a write transaction"),
                         (("sigint+kill",), "Ctrl-C + SIGKILL")):
        rs = [r for r in killed if r["kind"] in kinds]
        c = lambda p: sum(1 for r in rs if r["class"].startswith(p))  # noqa: E731
        fl.log(f"{label}: {len(rs)}; inside a write transaction: {c('write-tx')} (checkpoint "
               f"{c('write-tx:save_checkpoint')}, result commit {c('write-tx:finish')}, other "
               f"{c('write-tx') - c('write-tx:save_checkpoint') - c('write-tx:finish')}); during a WAL "
               f"checkpoint: {c('wal-checkpoint')}; outside any transaction: {c('no-tx')}")
    fl.log(f"Ctrl-C followed by SIGKILL: {sigint} (of which stopped by Ctrl-C before the kill: "
           f"{sum(1 for r in records if r['class'].startswith('stopped by Ctrl-C'))})")
    fl.log(f"kills that left a torn (uncommitted) WAL tail: {sum(1 for r in killed if (r.get('wal') or {}).get('torn'))}")
    fl.log(f"attempts: max {attempts[0]}, total {attempts[1]} for {total} runs; reference {t_ref:.1f} s, "
           f"final resume {t_final:.1f} s, whole test {time.time() - t0:.1f} s (seed {seed}); "
           f"failed by the poison-run rule and retried: {len(poisoned)}")
    t.check(not finished_early or len(mid) >= a.kills,
            f"the campaign finished after {len(killed)} kills; fewer than {a.kills} landed mid-run")
    t.check(len(mid) >= a.kills, f"only {len(mid)} kills landed mid-run (wanted >= {a.kills})")
    t.check(count("targeted-missed") == 0, f"{count('targeted-missed')} targeted kills missed their point")
    t.check(count("targeted:") == targeted,
            f"{count('targeted:')} of {targeted} targeted kills landed (the campaign ended before the rest)")
    rc = t.finish()
    if rc == 0 and not a.keep:
        shutil.rmtree(tmp, ignore_errors=True)
    elif rc != 0:
        fl.log(f"kept {tmp} for inspection")
    return rc


if __name__ == "__main__":
    sys.exit(main())
