#!/usr/bin/env python3
"""Flux error against the time step (issue 5 item 2b), from a finished dt campaign.

Usage: tests/bench/dt/flux_dt_report.py DB [--campaign NAME ...] [--also DB2:CAMPAIGN ...]
Reads every done run of the campaigns (default dt-flux and dt-flux-auto; grid axes contact_model,
initial.seed and time.dt, or a base "dt": "auto" -- then the dt result of the runs is used and
the row is marked auto), and per (model, dt) prints the ensemble mean of mass_flux_mean over the seeds with its standard error
(sample std / sqrt(n)), the relative difference to the smallest dt of the same model with its
1-sigma error bar (both standard errors combined), the steps per run, the relative cost (steps
ratio: the per-step cost does not depend on dt) and the median wall time of the stepping.
--also reads one more campaign from another database (e.g. dt-flux-auto re-run with a newer
engine into a fresh file, set against the reference ensemble of DB); its rows carry the file name.
Prints a Markdown table.
"""
import os
import argparse
import math
import sqlite3
import statistics
from collections import defaultdict

ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
ap.add_argument("db")
ap.add_argument("--campaign", action="append", help="campaign name (repeatable)")
ap.add_argument("--also", action="append", default=[], metavar="DB2:CAMPAIGN",
                help="also read CAMPAIGN from database DB2 (repeatable)")
a = ap.parse_args()
sources = [(a.db, c, "") for c in a.campaign or ["dt-flux", "dt-flux-auto"]]
for item in a.also:
    db2, _, campaign = item.rpartition(":")
    if not db2 or not campaign:
        ap.error(f"--also {item!r}: expected DB2:CAMPAIGN")
    sources.append((db2, campaign, f" [{os.path.basename(db2)}]"))
grid = defaultdict(dict)
cons = {}
for db, campaign, label in sources:
    con = cons.setdefault(db, sqlite3.connect(f"file:{db}?mode=ro", uri=True))
    for run, path, value in con.execute(
            "SELECT g.run_id, g.path, g.value FROM campaign_grid g JOIN runs r ON r.run_id = g.run_id "
            "WHERE g.campaign = ? AND r.state = 'done'", (campaign,)):
        grid[(db, label, run)][path] = value
groups = defaultdict(list)
for (db, label, run), axes in grid.items():
    con = cons[db]
    res = dict(con.execute("SELECT name, value FROM results WHERE run_id = ?", (run,)))
    wall = con.execute("SELECT wall_seconds FROM runs WHERE run_id = ?", (run,)).fetchone()[0]
    dt = (float(axes["time.dt"]), label) if "time.dt" in axes else (res["dt"], " (auto)" + label)
    groups[(axes["contact_model"], dt)].append(
        (res["mass_flux_mean"], res["steps"], wall or float("nan")))

print("| model | dt [s] | seeds | mean flux [kg/s] | rel. difference to smallest dt | steps | cost ratio | median wall [s] |")
print("|---|---|---|---|---|---|---|---|")
for model in sorted({m for m, _ in groups}):
    dts = sorted(dt for m, dt in groups if m == model)
    def stats(dt):
        q = [x[0] for x in groups[(model, dt)]]
        return statistics.fmean(q), statistics.stdev(q) / math.sqrt(len(q)) if len(q) > 1 else float("nan"), len(q)
    ref, ref_se, _ = stats(dts[0])
    ref_steps = statistics.median(x[1] for x in groups[(model, dts[0])])
    for dt in dts:
        m, se, n = stats(dt)
        rel = (m - ref) / ref
        rel_se = math.hypot(se, ref_se) / ref if dt != dts[0] else se / ref
        steps = statistics.median(x[1] for x in groups[(model, dt)])
        wall = statistics.median(x[2] for x in groups[(model, dt)])
        print(f"| {model} | {dt[0]:.3g}{dt[1]} | {n} | {m:.5f} ± {se:.1e} | {100 * rel:+.2f} % ± {100 * rel_se:.2f} % "
              f"| {steps:.0f} | {ref_steps / steps:.1f}x fewer | {wall:.1f} |")
