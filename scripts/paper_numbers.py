#!/usr/bin/env python3
"""The numbers docs/reproduction.md quotes, from a database holding the campaigns/paper/ campaigns.

Usage: scripts/paper_numbers.py DB
Prints Markdown: per claim of the paper, the table of our values it is judged on. Every number is
read from the stored results (pipeflow run + the analysis scalars stored with each run); nothing
is typed in.
"""
import json
import math

import numpy as np
import sqlite3
import sys
from collections import defaultdict

REGIME = {0: "jammed", 1: "steady", 2: "waves", 3: "free fall"}
RHO = 2650.0  # grain density of every campaign [kg/m^3]


def load(con, campaign):
    """{run_id: {"axes": {path: value}, "res": {name: value}, "state": s}} of one campaign."""
    runs = defaultdict(lambda: {"axes": {}, "res": {}, "state": None})
    for rid, path, value in con.execute(
            "SELECT run_id, path, value FROM campaign_grid WHERE campaign = ?", (campaign,)):
        try:
            value = json.loads(value)
        except (TypeError, ValueError):
            pass
        runs[rid]["axes"][path] = value
    for rid in runs:
        runs[rid]["state"] = con.execute("SELECT state FROM runs WHERE run_id = ?", (rid,)).fetchone()[0]
        runs[rid]["res"] = dict(con.execute("SELECT name, value FROM results WHERE run_id = ?", (rid,)))
    return runs


def vfd_scales(con, run_id, widths=(0.012, 0.05, 0.1, 0.33)):
    """Axial VFD over the second half of a run at coarser cells than the stored `vfd` (cell ~ D),
    from the stored maps n_s(z, t): per width w, VFD = 1/2 sum_c |a_c/N_a - b_c/N_b| averaged over
    samples, and its random-mixture floor: the same with each cell's grains re-drawn as species a
    with probability N_a/(N_a+N_b) (binomial, 3 draws, fixed seed). Returns [(w, vfd, floor)]."""
    m = {}
    for name, rows, cols, dz, data in con.execute(
            "SELECT name, rows, cols, dz, data FROM maps WHERE run_id = ?", (run_id,)):
        m[name] = np.frombuffer(data, dtype="<f4").reshape(rows, cols) * dz  # grains per bin
    if "density_s0" not in m or "density_s1" not in m:
        return []
    dz = con.execute("SELECT dz FROM maps WHERE run_id = ? LIMIT 1", (run_id,)).fetchone()[0]
    a, b = m["density_s0"], m["density_s1"]
    late = slice(a.shape[0] // 2, a.shape[0])
    rng = np.random.default_rng(1)
    out = []
    for w in widths:
        k = max(1, int(round(w / dz)))
        nc = a.shape[1] // k
        A = a[late, :nc * k].reshape(-1, nc, k).sum(2)
        B = b[late, :nc * k].reshape(-1, nc, k).sum(2)
        vfd = (0.5 * np.abs(A / A.sum(1, keepdims=True) - B / B.sum(1, keepdims=True)).sum(1)).mean()
        M = np.rint(A + B).astype(int)
        p = A.sum() / (A.sum() + B.sum())
        floor = []
        for _ in range(3):
            Ar = rng.binomial(M, p)
            Br = M - Ar
            floor.append((0.5 * np.abs(Ar / Ar.sum(1, keepdims=True) - Br / Br.sum(1, keepdims=True)).sum(1)).mean())
        out.append((k * dz, float(vfd), float(np.mean(floor))))
    return out


def tex_name(t):
    if not isinstance(t, dict) or t.get("kind", "none") == "none":
        return "none"
    if t["kind"] == "helix":
        return f"helix {1000 * t['pitch']:.0f} mm"
    if t["kind"] == "rings":
        return f"rings {1000 * t['pitch']:.0f} mm"
    return f"random {t.get('count', '')}"


def fmt(x, spec=".4f"):
    return "—" if x is None or (isinstance(x, float) and math.isnan(x)) else format(x, spec)


def table(grid_runs, texture_filter=None):
    """{(D/d, phi): run} of done runs (one texture when texture_filter is given)."""
    out = {}
    for r in grid_runs.values():
        a = r["axes"]
        if texture_filter is not None and tex_name(a.get("pipe.texture")) != texture_filter:
            continue
        out[(a.get("pipe.aspect_ratio"), a.get("volume_fraction"))] = r
    return out


def wave_check(grid, label):
    """Kinematic-wave check (paper Sec. III) on one texture's (D/d, phi) grid: predicted
    c = dq/dlambda (central differences over phi) against the measured wave_speed."""
    ars = sorted({k[0] for k in grid})
    phis = sorted({k[1] for k in grid})
    print(f"\nKinematic-wave check, {label} (paper Sec. III): predicted c = dq/dλ (λ = ρ φ π R², central "
          "differences over φ; + = downward, with the flow) against the measured wave_speed:\n")
    print("| D/d | φ | dq/dφ [kg/s] | predicted c [m/s] | measured wave_speed [m/s] | coherence | regime | signs agree |")
    print("|---|---|---|---|---|---|---|---|")
    agree = total = held_agree = held_total = 0
    for ar in ars:
        row = [p for p in phis if (ar, p) in grid and grid[(ar, p)]["state"] == "done"]
        for i, p in enumerate(row):
            lo, hi = row[max(i - 1, 0)], row[min(i + 1, len(row) - 1)]
            if lo == hi:
                continue
            dq = (grid[(ar, hi)]["res"]["mass_flux_mean"] - grid[(ar, lo)]["res"]["mass_flux_mean"]) / (hi - lo)
            R = 0.5 * ar * 0.0024
            c = dq / (RHO * math.pi * R * R)
            res = grid[(ar, p)]["res"]
            w = res.get("wave_speed")
            regime = REGIME.get(int(res.get("regime", -1)), "?")
            ok = "" if w is None or math.isnan(w) else ("yes" if (w > 0) == (c > 0) else "no")
            if ok:
                total += 1
                agree += ok == "yes"
                if regime in ("steady", "waves"):
                    held_total += 1
                    held_agree += ok == "yes"
            print(f"| {ar} | {p} | {dq:+.4f} | {c:+.3f} | {fmt(w, '+.3f')} | {fmt(res.get('wave_coherence'), '.2f')} "
                  f"| {regime} | {ok} |")
    print(f"\nSigns agree in {agree} of {total} grid points; in the held regimes (steady, waves) "
          f"{held_agree} of {held_total}.\n")


def main():
    if len(sys.argv) != 2 or sys.argv[1] in ("-h", "--help"):
        print(__doc__)
        return 2
    con = sqlite3.connect(f"file:{sys.argv[1]}?mode=ro", uri=True)
    names = {n for (n,) in con.execute("SELECT name FROM campaigns")}

    if "fig2-mono-plain" in names:
        f2 = table(load(con, "fig2-mono-plain"))
        ars = sorted({k[0] for k in f2})
        phis = sorted({k[1] for k in f2})
        print("### Fig. 2: monodisperse, plain pipe — mean flux [kg/s] (regime)\n")
        print("| D/d | " + " | ".join(f"φ = {p}" for p in phis) + " |")
        print("|---|" + "---|" * len(phis))
        for ar in ars:
            cells = []
            for p in phis:
                r = f2.get((ar, p))
                if r is None:
                    cells.append("—")
                elif r["state"] != "done":
                    cells.append(r["state"])
                else:
                    cells.append(f"{fmt(r['res'].get('mass_flux_mean'))} ({REGIME.get(int(r['res'].get('regime', -1)), '?')})")
            print(f"| {ar} | " + " | ".join(cells) + " |")
        print("\nFlux trend over the window (slope × window / mean; free fall grows by ~1 over [0.5, 1] s):\n")
        print("| D/d | " + " | ".join(f"φ = {p}" for p in phis) + " |")
        print("|---|" + "---|" * len(phis))
        for ar in ars:
            print(f"| {ar} | " + " | ".join(fmt(f2[(ar, p)]["res"].get("flux_trend_relative"), "+.2f")
                                          if (ar, p) in f2 and f2[(ar, p)]["state"] == "done" else "—"
                                          for p in phis) + " |")
        wave_check(f2, "plain pipe")


    mono = {}
    if "fig2-mono-plain" in names:
        mono["none"] = table(load(con, "fig2-mono-plain"))
    if "fig3-mono-helix" in names:
        f3 = load(con, "fig3-mono-helix")
        for t in ("helix 10 mm", "helix 50 mm"):
            mono[t] = table(f3, t)
        print("### Fig. 3: monodisperse — flux with a helix relative to the plain pipe, and U(50 mm) / U(10 mm)\n")
        print("| D/d | φ | plain [kg/s] | helix 10 mm | helix 50 mm | 10 mm / plain | 50 mm / plain | U(50)/U(10) |")
        print("|---|---|---|---|---|---|---|---|")
        for key in sorted(mono["helix 50 mm"]):
            q = {t: mono[t].get(key, {}).get("res", {}).get("mass_flux_mean") if mono[t].get(key, {}).get("state") == "done" else None
                 for t in mono}
            ratio = lambda a, b: fmt(q[a] / q[b], ".2f") if q.get(a) and q.get(b) else "—"
            print(f"| {key[0]} | {key[1]} | {fmt(q.get('none'))} | {fmt(q['helix 10 mm'])} | {fmt(q['helix 50 mm'])} "
                  f"| {ratio('helix 10 mm', 'none')} | {ratio('helix 50 mm', 'none')} | {ratio('helix 50 mm', 'helix 10 mm')} |")
        print()
        for t in ("helix 10 mm", "helix 50 mm"):
            wave_check(mono[t], t)

    if "fig5-6-binary-grid" in names:
        b = load(con, "fig5-6-binary-grid")
        print("### Figs. 5–6: binary mixture — flux against monodisperse, and segregation\n")
        print("| texture | D/d | φ | binary flux [kg/s] | mono flux [kg/s] | binary / mono | VFD | VFD random-mixture floor | Lacey M | regime |")
        print("|---|---|---|---|---|---|---|---|---|---|")
        for t in ("none", "helix 10 mm", "helix 50 mm"):
            bt = table(b, t)
            for key in sorted(bt):
                r = bt[key]
                if r["state"] != "done":
                    print(f"| {t} | {key[0]} | {key[1]} | {r['state']} | | | | | | |")
                    continue
                res = r["res"]
                m = mono.get(t, {}).get(key)
                mq = m["res"].get("mass_flux_mean") if m and m["state"] == "done" else None
                ratio = fmt(res["mass_flux_mean"] / mq, ".2f") if mq else "—"
                print(f"| {t} | {key[0]} | {key[1]} | {fmt(res['mass_flux_mean'])} | {fmt(mq)} | {ratio} "
                      f"| {fmt(res.get('vfd'), '.3f')} | {fmt(res.get('vfd_random'), '.3f')} | {fmt(res.get('lacey_index'), '.2f')} "
                      f"| {REGIME.get(int(res.get('regime', -1)), '?')} |")
        print()

    if "fig4-binary-textures" in names:
        f4 = load(con, "fig4-binary-textures")
        print("### Fig. 4 and textures: binary, φ = 0.2, D/d = 5, 2 s — segregation per texture (per seed)\n")
        print("| texture | seed | state | flux [kg/s] | VFD (window) | VFD (last tenth) | random floor | VFD / floor | Lacey M | texture frequency [1/s] |")
        print("|---|---|---|---|---|---|---|---|---|---|")
        for r in sorted(f4.values(), key=lambda r: (tex_name(r["axes"].get("pipe.texture")), r["axes"].get("initial.seed"))):
            res = r["res"]
            t = tex_name(r["axes"].get("pipe.texture"))
            if r["state"] != "done":
                print(f"| {t} | {r['axes'].get('initial.seed')} | {r['state']} | | | | | | | |")
                continue
            fl = res.get("vfd_random")
            print(f"| {t} | {r['axes'].get('initial.seed')} | done | {fmt(res['mass_flux_mean'])} | {fmt(res.get('vfd'), '.3f')} "
                  f"| {fmt(res.get('vfd_final'), '.3f')} | {fmt(fl, '.3f')} | {fmt(res['vfd'] / fl if fl else None, '.2f')} "
                  f"| {fmt(res.get('lacey_index'), '.2f')} | {fmt(res.get('texture_frequency'), '.1f')} |")
        print()
        print("Axial VFD at coarser cells, second half of each run, against its random-mixture floor "
              "(VFD / floor; 1 = mixed within noise):\n")
        rows = [r for r in sorted(f4.items(), key=lambda kv: (tex_name(kv[1]["axes"].get("pipe.texture")),
                                                             kv[1]["axes"].get("initial.seed"))) if r[1]["state"] == "done"]
        if rows:
            widths = [w for w, _, _ in vfd_scales(con, rows[0][0])]
            print("| texture | seed | " + " | ".join(f"{100 * w:.1f} cm cells" for w in widths) + " |")
            print("|---|---|" + "---|" * len(widths))
            for rid, r in rows:
                cells = " | ".join(f"{v:.3f} / {f:.3f} = {v / f:.2f}" for _, v, f in vfd_scales(con, rid))
                print(f"| {tex_name(r['axes'].get('pipe.texture'))} | {r['axes'].get('initial.seed')} | {cells} |")
        print()
    if "fig4b-binary-ratio2" in names:
        f4b = load(con, "fig4b-binary-ratio2")
        print("### Size ratio 2 (2.4 mm + 1.2 mm), φ = 0.2, D/d = 5, 1.5 s\n")
        print("| texture | state | flux [kg/s] | VFD | floor | Lacey M | VFD / floor at 1.2 / 5 / 10 / 33 cm |")
        print("|---|---|---|---|---|---|---|")
        for rid, r in sorted(f4b.items(), key=lambda kv: tex_name(kv[1]["axes"].get("pipe.texture"))):
            res = r["res"]
            if r["state"] != "done":
                print(f"| {tex_name(r['axes'].get('pipe.texture'))} | {r['state']} | | | | | |")
                continue
            sc = " / ".join(f"{v / f:.2f}" for _, v, f in vfd_scales(con, rid))
            print(f"| {tex_name(r['axes'].get('pipe.texture'))} | done | {fmt(res['mass_flux_mean'])} | {fmt(res.get('vfd'), '.3f')} "
                  f"| {fmt(res.get('vfd_random'), '.3f')} | {fmt(res.get('lacey_index'), '.2f')} | {sc} |")
        print()
    print("### Cost: wall time on this machine against LIGGGHTS at dt = 5e-7 s\n")
    print(f"LIGGGHTS estimate: Σ grains × (simulated time / 5e-7 s) / ({LIGGGHTS_RATE:.2g} particle-steps/s per core "
          "× 2 cores); the rate is the issue's figure for LIGGGHTS 3.8 on this machine (we measured 2.0–3.8e7, "
          "performance.md).\n")
    print("| campaign | runs done | grains × steps (ours) | wall [min], first start to last finish | LIGGGHTS estimate [h] | ratio |")
    print("|---|---|---|---|---|---|")
    for name in sorted(names):
        runs = load(con, name)
        done = [r for r in runs.values() if r["state"] == "done"]
        if not done:
            continue
        work = sum(r["res"]["particles"] * r["res"]["steps"] for r in done)
        lig = sum(r["res"]["particles"] * r["res"]["sim_time"] / 5e-7 for r in done) / (2 * LIGGGHTS_RATE)
        t0, t1 = con.execute(
            "SELECT min(julianday(r.started_at)), max(julianday(r.finished_at)) FROM runs r "
            "JOIN campaign_runs c ON c.run_id = r.run_id WHERE c.campaign = ?", (name,)).fetchone()
        wall = (t1 - t0) * 86400 if t0 and t1 else float("nan")
        print(f"| {name} | {len(done)} / {len(runs)} | {work:.3g} | {wall / 60:.1f} | {lig / 3600:.2f} | {lig / wall:.0f}× |")
    print()
    return 0


LIGGGHTS_RATE = 2.5e7  # particle-steps/s per core (issue 5's measured figure for LIGGGHTS 3.8)

if __name__ == "__main__":
    sys.exit(main())
