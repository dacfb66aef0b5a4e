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
        print("\nKinematic-wave check (paper Sec. III): predicted c = dq/dλ (λ = ρ φ π R², central "
              "differences over φ; + = downward, with the flow) against the measured wave_speed:\n")
        print("| D/d | φ | dq/dφ [kg/s] | predicted c [m/s] | measured wave_speed [m/s] | coherence | regime | signs agree |")
        print("|---|---|---|---|---|---|---|---|")
        agree = total = 0
        for ar in ars:
            row = [p for p in phis if (ar, p) in f2 and f2[(ar, p)]["state"] == "done"]
            for i, p in enumerate(row):
                lo, hi = row[max(i - 1, 0)], row[min(i + 1, len(row) - 1)]
                if lo == hi:
                    continue
                dq = (f2[(ar, hi)]["res"]["mass_flux_mean"] - f2[(ar, lo)]["res"]["mass_flux_mean"]) / (hi - lo)
                R = 0.5 * ar * 0.0024
                c = dq / (RHO * math.pi * R * R)
                res = f2[(ar, p)]["res"]
                w = res.get("wave_speed")
                ok = "" if w is None or math.isnan(w) else ("yes" if (w > 0) == (c > 0) else "no")
                if ok:
                    total += 1
                    agree += ok == "yes"
                print(f"| {ar} | {p} | {dq:+.4f} | {c:+.3f} | {fmt(w, '+.3f')} | {fmt(res.get('wave_coherence'), '.2f')} "
                      f"| {REGIME.get(int(res.get('regime', -1)), '?')} | {ok} |")
        print(f"\nSigns agree in {agree} of {total} grid points.\n")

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
    return 0


if __name__ == "__main__":
    sys.exit(main())
