#!/usr/bin/env python3
"""Compare the mass flux q(t) of a pipeflow run with a LIGGGHTS run of the same
initial state (helper of tests/bench/liggghts_side_by_side.sh).

  flux_compare.py pair --pipeflow-dir DIR --liggghts-flux FILE --scene S --seed N
                       --csv OUT.csv --json OUT.json
      DIR: `pipeflow simulate --out DIR` (timeseries.csv, summary.json, scene.json);
      FILE: LIGGGHTS fix print output of tests/liggghts/pipe.in ("time q" rows).
      Writes OUT.csv (time,q_pipeflow,q_liggghts,q_freefall every 1e-3 s) and
      OUT.json (the numbers below); prints one Markdown row per checkpoint.

  flux_compare.py report RUN.json ...
      Markdown tables (per run and, for a scene with several seeds, the ensemble)
      on stdout.

Numbers (all q in kg/s, positive downward):
  q at t = 0.05, 0.1, 0.15, 0.2 s (those <= T) for both codes and the free-fall
  reference q_ff = M g t / L (M = total grain mass, L = pipe length);
  mean_rel_diff   = mean over samples of |q_pf - q_lg| / q_lg (t > 0);
  bias            = sum(q_pf) / sum(q_lg) - 1 (the time-averaged flux, signed);
  t_split_1e-3/1e-2: first sample time at which |q_pf - q_lg| / q_lg exceeds 1e-3
                  or 1e-2 (when the two chaotic trajectories visibly part);
  late mean       = mean q over (T/2, T] of each code (after the split, for T = 0.2 s).
Ensemble (report, >= 2 seeds of a scene): mean +- sample std over seeds of q(T) and of the
late mean for each code, and the paired difference pipeflow - LIGGGHTS (same seed) as
mean +- standard error and in units of that standard error.
Pure Python 3 (no numpy needed).
"""
import csv
import json
import math
import statistics
import sys

G = 9.81
CHECKPOINTS = (0.05, 0.1, 0.15, 0.2)


def read_pipeflow(d):
    q = {}
    with open(f"{d}/timeseries.csv") as f:
        for row in csv.DictReader(f):
            q[round(float(row["time"]) * 1e3)] = float(row["mass_flux"])
    with open(f"{d}/summary.json") as f:
        summ = json.load(f)
    with open(f"{d}/scene.json") as f:
        scene = json.load(f)
    return q, summ, scene


def read_liggghts(path):
    q = {}
    with open(path) as f:
        for line in f:
            if line.startswith("#") or not line.strip():
                continue
            t, v = line.split()[:2]
            q[round(float(t) * 1e3)] = float(v)
    return q


def pair(a):
    qp, summ, scene = read_pipeflow(a.pipeflow_dir)
    ql = read_liggghts(a.liggghts_flux)
    M, L = summ["total_mass"], scene["pipe"]["length"]
    keys = sorted(k for k in qp if k in ql and k > 0)
    if not keys:
        sys.exit("flux_compare: no common sample times")
    with open(a.csv, "w") as f:
        f.write("time,q_pipeflow,q_liggghts,q_freefall\n")
        for k in keys:
            t = k * 1e-3
            f.write(f"{t:.6g},{qp[k]:.10g},{ql[k]:.10g},{M * G * t / L:.10g}\n")
    rel = [abs(qp[k] - ql[k]) / abs(ql[k]) for k in keys if ql[k] != 0]

    def split(tol):
        for k in keys:
            if ql[k] != 0 and abs(qp[k] - ql[k]) / abs(ql[k]) > tol:
                return k * 1e-3
        return None

    T = keys[-1] * 1e-3
    cps = [c for c in CHECKPOINTS if round(c * 1e3) in keys]
    if round(T * 1e3) not in [round(c * 1e3) for c in cps]:
        cps.append(T)
    late = [k for k in keys if k * 1e-3 > T / 2 + 1e-9]  # (T/2, T]: after the split
    out = {
        "scene": a.scene, "seed": a.seed, "T": T, "grains": summ["particles"],
        "texture_spheres": summ.get("texture_spheres", 0), "total_mass": M, "L": L,
        "checkpoints": [{"t": c, "q_pipeflow": qp[round(c * 1e3)],
                         "q_liggghts": ql[round(c * 1e3)], "q_freefall": M * G * c / L}
                        for c in cps],
        "mean_rel_diff": sum(rel) / len(rel),
        "bias": sum(qp[k] for k in keys) / sum(ql[k] for k in keys) - 1,
        "t_split_1e-3": split(1e-3), "t_split_1e-2": split(1e-2),
        "late_window": [T / 2, T],
        "late_mean_pipeflow": statistics.fmean(qp[k] for k in late),
        "late_mean_liggghts": statistics.fmean(ql[k] for k in late),
        "series": {"t": [k * 1e-3 for k in keys], "q_pipeflow": [qp[k] for k in keys],
                   "q_liggghts": [ql[k] for k in keys]},
        "pipeflow_particle_steps_per_second": summ.get("particle_steps_per_second"),
        "pipeflow_wall_seconds": summ.get("wall_seconds"),
    }
    with open(a.json, "w") as f:
        json.dump(out, f, indent=2)
    print(f"compare {a.scene} seed {a.seed}: q(T={T:g}) pipeflow {qp[keys[-1]]:.5g} LIGGGHTS "
          f"{ql[keys[-1]]:.5g} kg/s, mean |rel diff| {out['mean_rel_diff']:.2e}, "
          f"bias {out['bias']:+.2e}, split(1e-2) at {fmt(out['t_split_1e-2'])} s")


def fmt(x, p=4):
    return "—" if x is None else f"{x:.{p}g}"


def table(runs):
    lines = ["| scene | seed | t (s) | q pipeflow | q LIGGGHTS | pf/LG − 1 | q free fall M g t/L |",
             "|---|---|---|---|---|---|---|"]
    for r in runs:
        for c in r["checkpoints"]:
            lines.append(f"| {r['scene']} | {r['seed']} | {c['t']:g} | {c['q_pipeflow']:.4f} | "
                         f"{c['q_liggghts']:.4f} | {c['q_pipeflow'] / c['q_liggghts'] - 1:+.1e} | "
                         f"{c['q_freefall']:.4f} |")
    lines.append("")
    lines.append("| scene | seed | grains | mean abs rel diff | bias sum(q_pf)/sum(q_lg)−1 | "
                 "split at 1e-3 (s) | split at 1e-2 (s) | mean q over (T/2, T] pf / LG |")
    lines.append("|---|---|---|---|---|---|---|---|")
    for r in runs:
        lines.append(f"| {r['scene']} | {r['seed']} | {r['grains']} | {r['mean_rel_diff']:.1e} | "
                     f"{r['bias']:+.1e} | {fmt(r['t_split_1e-3'])} | {fmt(r['t_split_1e-2'])} | "
                     f"{r['late_mean_pipeflow']:.5f} / {r['late_mean_liggghts']:.5f} |")
    return "\n".join(lines)


def ensemble(runs):
    """Per scene with >= 2 seeds: mean +- sample std over seeds of q(T) and of the late mean,
    and the paired (same seed) difference pipeflow - LIGGGHTS."""
    lines = []
    for s in sorted({r["scene"] for r in runs}):
        rs = [r for r in runs if r["scene"] == s]
        if len(rs) < 2:
            continue
        if not lines:
            lines = ["| scene | seeds | quantity (kg/s) | pipeflow mean ± std | LIGGGHTS mean ± std | "
                     "paired diff. pf − LG ± s.e. | relative | diff. / s.e. |",
                     "|---|---|---|---|---|---|---|---|"]
        T = min(r["T"] for r in rs)

        def at_T(r, code):
            return [c for c in r["checkpoints"] if abs(c["t"] - T) < 1e-9][0][f"q_{code}"]

        for name, get in ((f"q(t = {T:g} s)", at_T),
                          (f"mean q over ({T / 2:g}, {T:g}] s",
                           lambda r, code: r[f"late_mean_{code}"])):
            p = [get(r, "pipeflow") for r in rs]
            g = [get(r, "liggghts") for r in rs]
            d = [x - y for x, y in zip(p, g)]
            n = len(rs)
            md, se = statistics.fmean(d), statistics.stdev(d) / math.sqrt(n)
            ml = statistics.fmean(g)
            z = md / se if se > 0 else float("nan")
            lines.append(f"| {s} | {' '.join(str(r['seed']) for r in rs)} | {name} | "
                         f"{statistics.fmean(p):.5f} ± {statistics.stdev(p):.5f} | "
                         f"{ml:.5f} ± {statistics.stdev(g):.5f} | {md:+.2e} ± {se:.1e} | "
                         f"{md / ml:+.2e} | {z:+.2f} |")
    return "\n".join(lines)


def ensemble_in_time(runs):
    """Per scene with >= 2 seeds: ensemble mean +- std of q(t) of both codes at a few times,
    and the paired difference (pf - LG) / mean q_LG as mean +- standard error, max |.|."""
    lines = []
    for s in sorted({r["scene"] for r in runs}):
        rs = [r for r in runs if r["scene"] == s and "series" in r]
        if len(rs) < 2:
            continue
        if not lines:
            lines = ["| scene | t (s) | pipeflow mean ± std | LIGGGHTS mean ± std | q free fall | "
                     "paired (pf − LG)/LG ± s.e. | max over seeds |pf − LG|/LG |",
                     "|---|---|---|---|---|---|---|"]
        T = min(r["T"] for r in rs)
        n = len(rs)
        for t in sorted({0.01, 0.025, 0.05, 0.075, 0.1, 0.125, 0.15, 0.175, 0.2, T}):
            if t > T + 1e-9:
                continue
            k = [round(x * 1e3) for x in rs[0]["series"]["t"]].index(round(t * 1e3))
            p = [r["series"]["q_pipeflow"][k] for r in rs]
            g = [r["series"]["q_liggghts"][k] for r in rs]
            d = [x - y for x, y in zip(p, g)]
            ml = statistics.fmean(g)
            ff = rs[0]["total_mass"] * G * t / rs[0]["L"]
            lines.append(f"| {s} | {t:g} | {statistics.fmean(p):.5f} ± {statistics.stdev(p):.5f} | "
                         f"{ml:.5f} ± {statistics.stdev(g):.5f} | {ff:.5f} | "
                         f"{statistics.fmean(d) / ml:+.1e} ± {statistics.stdev(d) / math.sqrt(n) / ml:.1e} | "
                         f"{max(abs(x) for x in d) / ml:.1e} |")
    return "\n".join(lines)


def report(paths):
    runs = []
    for p in paths:
        with open(p) as f:
            runs.append(json.load(f))
    runs.sort(key=lambda r: (r["scene"], r["seed"]))
    print(table(runs))
    e = ensemble(runs)
    if e:
        print("\nEnsemble over seeds (std = sample standard deviation over seeds):\n")
        print(e)
        print("\nEnsemble q(t) (kg/s), same seeds:\n")
        print(ensemble_in_time(runs))


def main():
    import argparse
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    p = sub.add_parser("pair")
    p.add_argument("--pipeflow-dir", required=True)
    p.add_argument("--liggghts-flux", required=True)
    p.add_argument("--scene", required=True)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--csv", required=True)
    p.add_argument("--json", required=True)
    r = sub.add_parser("report")
    r.add_argument("runs", nargs="+")
    a = ap.parse_args()
    if a.cmd == "pair":
        pair(a)
    else:
        report(a.runs)


if __name__ == "__main__":
    main()
