#!/usr/bin/env python3
"""The numbers docs/reproduction.md quotes, from a database holding the campaigns/paper/ campaigns.

Usage: scripts/paper_numbers.py DB
Prints Markdown: per claim of the paper, the table of our values it is judged on. Every number is
read from the stored results (pipeflow run + the analysis scalars stored with each run); nothing
is typed in.
"""
import json
import math

import sqlite3
import sys
from collections import defaultdict

try:
    import numpy as np

    import paper_segregation
    import seg_stats
except ImportError as e:  # never a silent skip: say which Debian package brings it
    sys.exit(f"paper_numbers.py: {e}: install python3-numpy and python3-scipy (scripts/setup.sh does) "
             "and run it with /usr/bin/python3")

REGIME = {0: "jammed", 1: "steady", 2: "waves", 3: "free fall"}
RHO = 2650.0  # grain density of every campaign [kg/m^3]


def load(con, campaign):
    """{run_id: {"axes": {path: value}, "res": {name: value}, "state": s, "params": scene}} of one campaign."""
    runs = defaultdict(lambda: {"axes": {}, "res": {}, "state": None, "params": None})
    for rid, path, value in con.execute(
            "SELECT run_id, path, value FROM campaign_grid WHERE campaign = ?", (campaign,)):
        try:
            value = json.loads(value)
        except (TypeError, ValueError):
            pass
        runs[rid]["axes"][path] = value
    for rid in runs:
        state, params = con.execute("SELECT state, params_json FROM runs WHERE run_id = ?", (rid,)).fetchone()
        runs[rid]["state"], runs[rid]["params"] = state, json.loads(params)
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
    if "count" in t:
        return f"random {t['count']}"
    return f"random, coverage {t.get('coverage', '?')}"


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


def grid_of_result(grid, ars, phis, name, spec):
    """One stored result of a (D/d, phi) grid as a Markdown table: D/d rows, phi columns."""
    print("| D/d | " + " | ".join(f"φ = {p}" for p in phis) + " |")
    print("|---|" + "---|" * len(phis))
    for ar in ars:
        print(f"| {ar} | " + " | ".join(fmt(grid[(ar, p)]["res"].get(name), spec)
                                      if (ar, p) in grid and grid[(ar, p)]["state"] == "done" else "—"
                                      for p in phis) + " |")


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


SEARCH = [("seg-ratio-1.33", "4:3", 1.8), ("seg-ratio-1.5", "3:2", 1.6), ("seg-ratio-2", "2", 1.2),
          ("seg-ratio-3", "3", 0.8)]


def tex_dg(t, small):
    """Texture label with the texture grains' size: large (2.4 mm) or small (the mixture's small grain)."""
    name = tex_name(t)
    if isinstance(t, dict) and "grain_diameter" in t:
        name += ", d_g " + ("large" if abs(t["grain_diameter"] - 0.0024) < 1e-9 else "small")
    return name


def seed_mean(runs, key):
    vals = [r["res"].get(key) for r in runs]
    vals = [v for v in vals if v is not None and math.isfinite(v)]
    return sum(vals) / len(vals) if vals else float("nan")


def slope_of(runs, base):
    """Mean slope over the seeds and its standard error sqrt(sum se^2) / n [1/s]."""
    pairs = [(r["res"].get(base + "_slope"), r["res"].get(base + "_slope_stderr")) for r in runs]
    pairs = [(a, b) for a, b in pairs if a is not None and b is not None and math.isfinite(a) and math.isfinite(b)]
    if not pairs:
        return float("nan"), float("nan")
    return sum(a for a, _ in pairs) / len(pairs), math.sqrt(sum(b * b for _, b in pairs)) / len(pairs)


def search_tables(con, names):
    """The segregation search (campaigns/paper/seg-*): per size ratio and texture, mean over seeds."""
    rows = []  # (ratio label, texture label, plain?, stats)
    for camp, label, small in SEARCH:
        if camp not in names:
            continue
        groups = defaultdict(list)
        for r in load(con, camp).values():
            groups[json.dumps(r["axes"].get("pipe.texture"), sort_keys=True)].append(r)
        print(f"### Segregation search, size ratio {label} (2.4 mm + {small} mm), `{camp}`: mean over the seeds\n")
        print("| texture | runs done | flux [kg/s] | VFD / floor | Lacey / floor | S_r (per seed) | S_r / floor | dS_r/dt [1/s] "
              "| texture collisions per grain per s, large / small | small / large | texture_frequency [1/s] | wall, large / small | fastest approach [m/s] |")
        print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
        for key in sorted(groups, key=lambda k: (json.loads(k).get("kind") != "none", k)):
            runs = groups[key]
            tex = json.loads(key)
            done = [r for r in runs if r["state"] == "done"]
            st = {k: seed_mean(done, k) for k in (
                "mass_flux_mean", "vfd_last_third_over_floor", "lacey_last_third_over_floor", "radial_segregation",
                "radial_last_third_over_floor", "collision_rate_texture_s0", "collision_rate_texture_s1",
                "texture_frequency", "collision_rate_wall_s0", "collision_rate_wall_s1", "max_approach_speed")}
            st["slope"], st["slope_se"] = slope_of(done, "radial")
            st["vfd_slope"], st["vfd_slope_se"] = slope_of(done, "vfd")
            plain = tex.get("kind") == "none"
            ratio = st["collision_rate_texture_s1"] / st["collision_rate_texture_s0"] if not plain and st["collision_rate_texture_s0"] else float("nan")
            st["coll_ratio"] = ratio
            rows.append((label, tex_dg(tex, small), plain, st, len(done)))
            per_seed = ", ".join(fmt(r["res"].get("radial_segregation"), "+.3f")
                                 for r in sorted(done, key=lambda r: r["axes"].get("initial.seed", 0)))
            grows = "" if not math.isfinite(st["slope"]) else (" ↑" if st["slope"] > 2 * st["slope_se"] else " ↓" if st["slope"] < -2 * st["slope_se"] else "")
            print(f"| {tex_dg(tex, small)} | {len(done)} / {len(runs)} | {fmt(st['mass_flux_mean'])} "
                  f"| {fmt(st['vfd_last_third_over_floor'], '.2f')} | {fmt(st['lacey_last_third_over_floor'], '.2f')} "
                  f"| {fmt(st['radial_segregation'], '+.3f')} ({per_seed}) | {fmt(st['radial_last_third_over_floor'], '.1f')} "
                  f"| {fmt(st['slope'], '+.4f')} ± {fmt(st['slope_se'], '.4f')}{grows} "
                  f"| {fmt(st['collision_rate_texture_s0'], '.3g')} / {fmt(st['collision_rate_texture_s1'], '.3g')} "
                  f"| {fmt(ratio, '.2f')} | {fmt(st['texture_frequency'], '.3g')} "
                  f"| {fmt(st['collision_rate_wall_s0'], '.3g')} / {fmt(st['collision_rate_wall_s1'], '.3g')} "
                  f"| {fmt(st['max_approach_speed'], '.3g')} |")
        print()
    if not rows:
        return
    print("### Segregation search: summary\n")
    k = seg_stats.SIGMAS
    sig = [r for r in rows if math.isfinite(r[3]["slope"]) and abs(r[3]["slope"]) > k * r[3]["slope_se"]]
    up = [r for r in sig if r[3]["slope"] > 0]
    m = sum(1 for r in rows if math.isfinite(r[3]["slope"]))
    print(f"- points (ratio × texture, seeds averaged): {len(rows)}; radial index growing beyond {k:.0f} standard errors "
          f"at {len(up)}, falling at {len(sig) - len(up)} (chance alone: {seg_stats.chance_hits(m):.2f} each way of {m}): "
          + ", ".join(f"{r[0]} {r[1]} ({r[3]['slope']:+.4f} ± {r[3]['slope_se']:.4f} /s)" for r in sig))
    vsig = [r for r in rows if math.isfinite(r[3]["vfd_slope"]) and r[3]["vfd_slope"] > k * r[3]["vfd_slope_se"]]
    mv = sum(1 for r in rows if math.isfinite(r[3]["vfd_slope"]))
    print(f"- axial VFD growing beyond {k:.0f} standard errors at {len(vsig)} points "
          f"(chance alone: {seg_stats.chance_hits(mv):.2f} of {mv}): "
          + (", ".join(f"{r[0]} {r[1]}" for r in vsig) or "none"))
    for label in dict.fromkeys(r[0] for r in rows):
        sub = [r for r in rows if r[0] == label]
        plain = [r[3]["radial_segregation"] for r in sub if r[2]]
        tex = [r[3]["radial_segregation"] for r in sub if not r[2] and math.isfinite(r[3]["radial_segregation"])]
        vf = [r[3]["vfd_last_third_over_floor"] for r in sub if math.isfinite(r[3]["vfd_last_third_over_floor"])]
        cr = [r[3]["coll_ratio"] for r in sub if math.isfinite(r[3]["coll_ratio"])]
        print(f"- ratio {label}: S_r plain pipe {', '.join(f'{x:+.3f}' for x in plain) or '—'}; textured "
              f"{min(tex):+.3f} … {max(tex):+.3f}; VFD / floor {min(vf):.2f} … {max(vf):.2f}; small/large texture "
              f"collision rate per grain {min(cr):.2f} … {max(cr):.2f}" if tex and vf and cr else f"- ratio {label}: incomplete")
    # The paper's ordering (50 mm above 10 mm, textured above plain), per ratio and texture-grain size.
    def sr(label, name):
        m = [r[3]["radial_segregation"] for r in rows if r[0] == label and r[1] == name]
        return m[0] if m else float("nan")
    for label in dict.fromkeys(r[0] for r in rows):
        plain = sr(label, "none")
        parts = [f"d_g {g}: {fmt(sr(label, f'helix 50 mm, d_g {g}'), '+.3f')} against {fmt(sr(label, f'helix 10 mm, d_g {g}'), '+.3f')}"
                 for g in ("small", "large")]
        print(f"- ratio {label}, S_r of the 50 mm helix against the 10 mm helix: {'; '.join(parts)} (plain pipe {fmt(plain, '+.3f')})")
    # Mechanism: does the radial index follow the species' difference in texture collision rate?
    # The ratios span two orders of magnitude: rank correlations, not Pearson's. Both rise with the
    # size ratio (the plain pipe's S_r too, without any texture collision), so the pooled one can be
    # the size ratio's alone: the same within each size ratio, and on S_r above the plain pipe.
    pooled, within, excess = seg_stats.stratified_spearman(
        [(r[0], r[2], r[3]["coll_ratio"], r[3]["radial_segregation"]) for r in rows])
    if pooled[2] >= 3:
        print(f"- mechanism check over the {pooled[2]} textured points: Spearman rank correlation of S_r with the "
              f"small/large texture collision rate ratio ρ = {pooled[0]:+.2f} (two-sided p = {pooled[1]:.3g})")
        parts = [f"ratio {g}: ρ = {rho:+.2f} (p = {p:.2g}, {n} points)" for g, (rho, p, n) in within.items() if n >= 3]
        if parts:
            print("- the same within each size ratio: " + "; ".join(parts))
        if excess[2] >= 3:
            print(f"- S_r above the plain pipe of its size ratio against the collision rate ratio, over {excess[2]} "
                  f"points: ρ = {excess[0]:+.2f} (p = {excess[1]:.2g})")
    if "seg-ratio-1.33-L1" in names:
        short = {json.dumps(r["axes"].get("pipe.texture"), sort_keys=True): r for r in load(con, "seg-ratio-1.33").values()
                 if r["axes"].get("initial.seed") == 1}
        print("- length check, ratio 4:3, seed 1: L = 1 m against L = 0.1 m:")
        for r in load(con, "seg-ratio-1.33-L1").values():
            k = json.dumps(r["axes"].get("pipe.texture"), sort_keys=True)
            s = short.get(k)
            if s is None or r["state"] != "done" or s["state"] != "done":
                continue
            a, b = r["res"], s["res"]
            print(f"  {tex_dg(r['axes'].get('pipe.texture'), 1.8)}: S_r {a['radial_segregation']:+.3f} against "
                  f"{b['radial_segregation']:+.3f} (floor {a['radial_random']:.4f} / {b['radial_random']:.4f}; S_r / floor in "
                  f"the last third {a['radial_last_third_over_floor']:.1f} / {b['radial_last_third_over_floor']:.1f}), "
                  f"dS_r/dt {a['radial_slope']:+.4f} ± {a['radial_slope_stderr']:.4f} against "
                  f"{b['radial_slope']:+.4f} ± {b['radial_slope_stderr']:.4f} /s, VFD / floor "
                  f"{a['vfd_last_third_over_floor']:.2f} / {b['vfd_last_third_over_floor']:.2f}, flux "
                  f"{a['mass_flux_mean']:.4g} / {b['mass_flux_mean']:.4g} kg/s, stop {r['state']}")
    print()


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
        grid_of_result(f2, ars, phis, "flux_trend_relative", "+.2f")
        print("\nBulk speed [m/s] (the stored `bulk_speed`: mean grain velocity over the window; free fall: "
              "g × 0.75 s = 7.355 m/s at the window's middle):\n")
        grid_of_result(f2, ars, phis, "bulk_speed", ".3f")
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
    search_tables(con, names)
    if paper_segregation.PAPER in names:
        paper_segregation.paper_scale(con, load(con, paper_segregation.PAPER),
                                      load(con, paper_segregation.CONTROLS) if paper_segregation.CONTROLS in names else {})
    if paper_segregation.MAP in names:
        paper_segregation.fig6_map(con, load(con, paper_segregation.MAP),
                                   load(con, paper_segregation.PAPER) if paper_segregation.PAPER in names else None)
    print("### Cost: wall time on this machine against LIGGGHTS at dt = 5e-7 s\n")
    print(f"LIGGGHTS estimate: Σ grains × (simulated time / 5e-7 s) / ({LIGGGHTS_RATE:.2g} particle-steps/s per core "
          "× 2 cores); the rate is the issue's figure for LIGGGHTS 3.8 on this machine (we measured 2.0–3.8e7, "
          "performance.md).\n")
    print("Ours: the runs' stepping time summed and divided by the 2 threads (a campaign's wall time with both cores "
          "busy; it does not count an interruption, but it does count other work sharing the cores), and the span "
          "from the first start to the last finish (which counts both).\n")
    print("| campaign | runs done | grains × steps (ours) | Σ stepping / 2 [min] | first start to last finish [min] | LIGGGHTS estimate [h] | ratio (Σ stepping / 2) |")
    print("|---|---|---|---|---|---|---|")
    totals = defaultdict(lambda: [0, 0, 0.0, 0.0, 0.0])  # group: runs done, runs, work, busy, LIGGGHTS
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
        span = (t1 - t0) * 86400 if t0 and t1 else float("nan")
        busy = con.execute(
            "SELECT sum(r.wall_seconds) FROM runs r JOIN campaign_runs c ON c.run_id = r.run_id "
            "WHERE c.campaign = ? AND r.state = 'done'", (name,)).fetchone()[0] / 2
        print(f"| {name} | {len(done)} / {len(runs)} | {work:.3g} | {busy / 60:.1f} | {span / 60:.1f} | {lig / 3600:.2f} "
              f"| {lig / busy:.0f}× |")
        t = totals["the segregation search (seg-ratio-*)" if name.startswith("seg-ratio-")
                   else "the paper-scale segregation (seg-paper-*, seg-fig6-map)" if name.startswith("seg-")
                   else "the figure campaigns (fig*)"]
        for i, v in enumerate((len(done), len(runs), work, busy, lig)):
            t[i] += v
    for group, (nd, n, work, busy, lig) in sorted(totals.items()):
        print(f"| **{group}** | {nd} / {n} | {work:.3g} | {busy / 60:.1f} | | {lig / 3600:.2f} | {lig / busy:.0f}× |")
    print()
    return 0


LIGGGHTS_RATE = 2.5e7  # particle-steps/s per core: LIGGGHTS 3.8 on this machine (docs/reproduction.md, docs/performance.md)

if __name__ == "__main__":
    sys.exit(main())
