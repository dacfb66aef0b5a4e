"""Segregation at the paper's own scale: the tables and verdicts of docs/reproduction.md
for campaigns seg-paper-pipe (+ its controls seg-paper-pipe-layering) and seg-fig6-map.

Called by scripts/paper_numbers.py with runs loaded as {run_id: {"axes", "res", "state"}}; every
number is read from the stored results, the criterion is the one reproduction.md wrote down before
the runs, and the statistics are scripts/seg_stats.py's.
"""
import json
import math

import numpy as np

import seg_stats as st

PAPER = "seg-paper-pipe"
CONTROLS = "seg-paper-pipe-layering"
MAP = "seg-fig6-map"
SQRT_HALF_PI = math.sqrt(math.pi / 2)  # E|X| = sqrt(2/pi) sd for a normal X: radial_random -> sd


def wall_name(t):
    """A wall in words: 'plain pipe', '50 mm helix of 2.4 mm grains', ..."""
    if not isinstance(t, dict) or t.get("kind", "none") == "none":
        return "plain pipe"
    grains = f" of {1000 * t['grain_diameter']:.1f} mm grains" if "grain_diameter" in t else ""
    if t["kind"] == "helix":
        return f"{1000 * t['pitch']:.0f} mm helix{grains}"
    if t["kind"] == "rings":
        return f"rings every {1000 * t['pitch']:.0f} mm{grains}"
    return f"random spots{grains}"


def key_of(t):
    return json.dumps(t, sort_keys=True)


def f(x, spec):
    return "—" if not st.finite(x) else format(x, spec)


def pm(x, e, spec=".3f"):
    """x ± e, the error at x's precision."""
    if not st.finite(x):
        return "—"
    return f"{x:{spec}} ± {e:.{spec.split('.')[-1]}}" if st.finite(e) else f"{x:{spec}}"


def described(runs):
    """'L = 1 m, 5 s' from the first run's stored scene."""
    for r in runs.values():
        sc = r.get("params")
        if sc:
            return f"L = {sc['pipe']['length']:g} m, {sc['time']['duration']:g} s"
    return ""


def vfd_snapshot_spread(con, run_id, rows_every=25, draws=4, seed=1):
    """Spread (sd) of one snapshot's VFD / floor in a random mixture with this run's grains and
    cells: each cell's grains re-drawn as small with the pipe's share (binomial), the VFD of the
    draw divided by the floor formula (analysis/segregation.hpp), over the window's rows
    (every rows_every-th) and `draws` draws each. Cells as pipeflow's `vfd`: L / `vfd_cell_width` cells
    of whole bins (bin j -> cell floor(j cells / cols)). NaN without the maps."""
    m = {}
    for name, rows, cols, dz, data, t0, dt in con.execute(
            "SELECT name, rows, cols, dz, data, t0, dt FROM maps WHERE run_id = ? AND name LIKE 'density_s%'",
            (run_id,)):
        m[name] = (np.frombuffer(data, dtype="<f4").reshape(rows, cols).astype(float) * dz, t0, dt)
    if "density_s0" not in m or "density_s1" not in m:
        return float("nan")
    a, t0, dt = m["density_s0"]
    b = m["density_s1"][0]
    scene = json.loads(con.execute("SELECT params_json FROM runs WHERE run_id = ?", (run_id,)).fetchone()[0])
    length, transient = scene["pipe"]["length"], scene["time"]["transient"]
    width = con.execute("SELECT value FROM results WHERE run_id = ? AND name = 'vfd_cell_width'", (run_id,)).fetchone()
    if not width or not st.finite(width[0]) or width[0] <= 0:
        return float("nan")
    cols = a.shape[1]
    cells = max(1, int(round(length / width[0])))
    cell_of = (np.arange(cols) * cells) // cols
    first = int(math.ceil((transient - t0) / dt - 1e-9)) if dt > 0 else 0
    rng = np.random.default_rng(seed)
    ratios = []
    for r in range(max(first, 0), a.shape[0], rows_every):
        A = np.bincount(cell_of, weights=a[r], minlength=cells)
        B = np.bincount(cell_of, weights=b[r], minlength=cells)
        M = np.rint(A + B).astype(int)
        n = M.sum()
        na = int(round(A.sum()))
        if n < 2 or na < 1 or na >= n:
            continue
        p = na / n
        pk = M / n
        floor = 0.5 * np.sum(np.sqrt(2 / np.pi * pk * (1 - pk) * (1 / na + 1 / (n - na))))
        for _ in range(draws):
            Ar = rng.binomial(M, p)
            Br = M - Ar
            if Ar.sum() == 0 or Br.sum() == 0:
                continue
            ratios.append(0.5 * np.abs(Ar / Ar.sum() - Br / Br.sum()).sum() / floor)
    return float(np.std(ratios, ddof=1)) if len(ratios) > 1 else float("nan")


class Run:
    """One run's segregation numbers, each a window mean with its error (reproduction.md: the
    larger of the batch-means error and a random mixture's snapshot spread)."""

    def __init__(self, con, rid, r):
        res = r["res"]
        g = lambda k: res.get(k) if st.finite(res.get(k)) else float("nan")
        self.rid, self.state, self.axes = rid, r["state"], r["axes"]
        self.seed = r["axes"].get("initial.seed")
        self.flux = g("mass_flux_mean")
        self.sr = g("radial_segregation")
        self.sr_err = st.run_error(g("radial_segregation_stderr"), g("radial_random") * SQRT_HALF_PI)
        self.sr_slope, self.sr_slope_err = g("radial_slope"), g("radial_slope_stderr")
        self.sr_start_slope, self.sr_start_err = g("radial_slope_from_start"), g("radial_slope_from_start_stderr")
        self.sr_build = g("radial_build_up_time")
        self.vfd = g("vfd_over_floor")
        spread = vfd_snapshot_spread(con, rid) if r["state"] == "done" else float("nan")
        self.vfd_spread = spread
        self.vfd_err = st.run_error(g("vfd_over_floor_stderr"), spread)
        self.vfd_slope, self.vfd_slope_err = g("vfd_over_floor_slope"), g("vfd_over_floor_slope_stderr")
        self.vfd_build = g("vfd_over_floor_build_up_time")
        self.core = g("core_share") - g("core_share_random")
        self.core_err = st.run_error(g("core_share_stderr"), g("core_share_noise"))
        self.u = {k: (g(f"radial_u_s{k}"), g(f"radial_u_stderr_s{k}")) for k in range(2)}
        self.layer = self.layer_err = self.excess = self.excess_err = float("nan")


def load_runs(con, runs):
    return [Run(con, rid, r) for rid, r in runs.items()]


def attach_layering(mixture, controls):
    """E_r = S_r - S_r,layer for every mixture run whose wall has both single-species controls
    (docs/analysis.md, "Layering control"); the controls' seeds are averaged."""
    u = {}  # (wall key, diameter) -> [(u, se)]
    for c in controls:
        if c.state != "done":
            continue
        sp = c.axes.get("species")
        if not (isinstance(sp, list) and len(sp) == 1):
            continue
        u.setdefault((key_of(c.axes.get("pipe.texture")), sp[0]["diameter"]), []).append(c.u[0])
    mean = lambda xs: (sum(x for x, _ in xs) / len(xs), math.sqrt(sum(e * e for _, e in xs)) / len(xs))
    for m in mixture:
        wall = key_of(m.axes.get("pipe.texture"))
        ds = sorted({k[1] for k in u if k[0] == wall})
        if len(ds) < 2:
            continue
        (us, es), (ul, el) = mean(u[(wall, ds[0])]), mean(u[(wall, ds[-1])])
        m.layer, m.layer_err = us - ul, st.combined_error(es, el)
        m.excess, m.excess_err = m.sr - m.layer, st.combined_error(m.sr_err, m.layer_err)


def by_wall(runs):
    out = {}
    for r in runs:
        out.setdefault(key_of(r.axes.get("pipe.texture")), []).append(r)
    for v in out.values():
        v.sort(key=lambda r: r.seed)
    return out


def above(a, b, value, error):
    """(difference, its error, p, a stands SIGMAS errors above b) of one measure of two runs."""
    d, e = value(a) - value(b), st.combined_error(error(a), error(b))
    return d, e, st.above_p(d, e), st.finite(d, e) and e > 0 and d > st.SIGMAS * e


MEASURES = {  # name: (value, error, slope, slope error)
    "E_r": (lambda r: r.excess, lambda r: r.excess_err, lambda r: r.sr_slope, lambda r: r.sr_slope_err),
    "VFD / floor": (lambda r: r.vfd, lambda r: r.vfd_err, lambda r: r.vfd_slope, lambda r: r.vfd_slope_err),
}


def paper_scale(con, runs, controls):
    """Campaign (a): the per-run table, the per-wall means and the verdicts of claims 5 and 6."""
    mixture = load_runs(con, runs)
    attach_layering(mixture, load_runs(con, controls) if controls else [])
    walls = by_wall(mixture)
    print(f"### Segregation at the paper's scale (`{PAPER}`): 2.4 + 1.2 mm, φ = 0.2, D/d = 5, {described(runs)}\n")
    print("Errors: the larger of the batch-means error and a random mixture's snapshot spread "
          "(reproduction.md). E_r = S_r − S_r,layer from the single-species controls "
          f"(`{CONTROLS}`). Slopes over the window [1, 5] s; ↑ = grows (slope > 3 errors).\n")
    print("| wall | seed | state | flux [kg/s] | S_r | S_r,layer | E_r | dS_r/dt [1/s] | S_r build-up [s] "
          "| VFD / floor | d(VFD/floor)/dt [1/s] | core share − random |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    growth_p, growth_rows = [], []
    for wall, rs in sorted(walls.items(), key=lambda kv: (json.loads(kv[0]).get("kind") != "none", kv[0])):
        for r in rs:
            if r.state != "done":
                print(f"| {wall_name(json.loads(wall))} | {r.seed} | {r.state} |" + " |" * 9)
                continue
            up = lambda s, e: " ↑" if st.grows(s, e) else ""
            print(f"| {wall_name(json.loads(wall))} | {r.seed} | done | {f(r.flux, '.4f')} | {pm(r.sr, r.sr_err)} "
                  f"| {pm(r.layer, r.layer_err)} | {pm(r.excess, r.excess_err)} "
                  f"| {pm(r.sr_slope, r.sr_slope_err, '+.4f')}{up(r.sr_slope, r.sr_slope_err)} | {f(r.sr_build, '.2f')} "
                  f"| {pm(r.vfd, r.vfd_err, '.2f')} | {pm(r.vfd_slope, r.vfd_slope_err, '+.3f')}{up(r.vfd_slope, r.vfd_slope_err)} "
                  f"| {pm(r.core, r.core_err, '+.4f')} |")
            for name, (_, _, s, e) in MEASURES.items():
                growth_p.append(st.growth_p(s(r), e(r)))
                growth_rows.append(f"{wall_name(json.loads(wall))}, seed {r.seed}, {name}")
    found = st.benjamini_hochberg(growth_p)
    m = sum(1 for p in growth_p if st.finite(p))
    hits = sum(1 for i, p in enumerate(growth_p) if st.finite(p) and p <= st.GROWTH_P)
    print(f"\nGrowth tests: {m}; passing the 3-error rule: {hits} (chance alone: {st.chance_hits(m):.2f}); "
          f"Benjamini–Hochberg discoveries at 5 %: {sum(found)}"
          + (": " + "; ".join(g for g, x in zip(growth_rows, found) if x) if any(found) else "") + "\n")
    verdicts(walls)


def pick(walls, kind, pitch=None, grain=None):
    for k, rs in walls.items():
        t = json.loads(k)
        if t.get("kind", "none") != kind:
            continue
        if pitch is not None and abs(t.get("pitch", 0) - pitch) > 1e-9:
            continue
        if grain is not None and abs(t.get("grain_diameter", 0) - grain) > 1e-9:
            continue
        return {r.seed: r for r in rs if r.state == "done"}
    return {}


def seeds_above(a, b, measure):
    """Seeds where run a's measure stands 3 errors above run b's of the same seed and grows."""
    value, error, slope, serr = MEASURES[measure]
    out = []
    for seed in sorted(set(a) & set(b)):
        d, e, _, is_above = above(a[seed], b[seed], value, error)
        out.append((seed, d, e, is_above, st.grows(slope(a[seed]), serr(a[seed]))))
    return out


def verdicts(walls):
    plain = pick(walls, "none")
    h10 = pick(walls, "helix", 0.01, 0.0024)
    print("Criterion (reproduction.md, written before the runs) applied:\n")
    for grain in (0.0024, 0.0012):
        h50 = pick(walls, "helix", 0.05, grain)
        for measure in MEASURES:
            rows = seeds_above(h50, plain, measure)
            plain_grows = sum(st.grows(MEASURES[measure][2](r), MEASURES[measure][3](r)) for r in plain.values())
            both = sum(1 for *_, a, g in rows if a and g)
            only = sum(1 for *_, a, g in rows if a and not g)
            detail = "; ".join(f"seed {s}: {d:+.3f} ± {e:.3f}{' above' if a else ''}{', grows' if g else ''}"
                               for s, d, e, a, g in rows if st.finite(d))
            print(f"- claim 5, 50 mm helix of {1000 * grain:.1f} mm grains against the plain pipe, {measure}: "
                  f"above and growing in {both} of {len(rows)} seeds, above without growing in {only}; "
                  f"the plain pipe's grows in {plain_grows} of {len(plain)} ({detail or 'no pair of done runs'})")
    h50 = pick(walls, "helix", 0.05, 0.0024)
    for measure in MEASURES:
        rows = seeds_above(h50, h10, measure)
        n = sum(1 for *_, a, _ in rows if a)
        detail = "; ".join(f"seed {s}: {d:+.3f} ± {e:.3f}" for s, d, e, *_ in rows if st.finite(d))
        print(f"- claim 6, 50 mm against 10 mm helix (2.4 mm grains), {measure}: 3 errors above in {n} of "
              f"{len(rows)} seeds ({detail or 'no pair of done runs'})")
    print()


def seed_pooled(rs, value, error):
    """Mean over the done seeds and its error sqrt(sum e^2) / n."""
    pairs = [(value(r), error(r)) for r in rs if r.state == "done" and st.finite(value(r), error(r))]
    if not pairs:
        return float("nan"), float("nan"), 0
    return (sum(v for v, _ in pairs) / len(pairs), math.sqrt(sum(e * e for _, e in pairs)) / len(pairs), len(pairs))


def fig6_map(con, runs, paper_runs=None):
    """Campaign (b): per wall a D/d x phi grid of VFD / floor (seeds pooled) with the
    Benjamini-Hochberg verdict over all points, the core share beside it, and the check at (0.2, 5)
    against campaign (a)."""
    rs = load_runs(con, runs)
    points = {}
    for r in rs:
        a = r.axes
        points.setdefault((key_of(a.get("pipe.texture")), a.get("pipe.aspect_ratio"), a.get("volume_fraction")), []).append(r)
    stats_of = {k: seed_pooled(v, lambda r: r.vfd, lambda r: r.vfd_err) for k, v in points.items()}
    core_of = {k: seed_pooled(v, lambda r: r.core, lambda r: r.core_err) for k, v in points.items()}
    keys = sorted(points)
    pvals = [st.above_p(stats_of[k][0] - 1, stats_of[k][1]) for k in keys]
    found = dict(zip(keys, st.benjamini_hochberg(pvals)))
    spreads = [r.vfd_spread for r in rs if st.finite(r.vfd_spread)]
    print(f"### Fig. 6 at size ratio 2 (`{MAP}`): VFD / floor over φ × D/d, {described(runs)}\n")
    if spreads:
        print(f"Noise: one snapshot of a random mixture spreads VFD / floor by {min(spreads):.2f}–{max(spreads):.2f} "
              f"(sd, by point; median {float(np.median(spreads)):.2f}), so a point of 2 seeds resolves 1 + 3 × "
              f"{float(np.median(spreads)) / math.sqrt(2):.2f} at the median.\n")
    ars = sorted({k[1] for k in keys})
    phis = sorted({k[2] for k in keys})
    walls = sorted({k[0] for k in keys}, key=lambda w: (json.loads(w).get("kind") != "none", w))
    m = sum(1 for p in pvals if st.finite(p))
    for w in walls:
        print(f"**{wall_name(json.loads(w))}**: VFD / floor, seeds pooled (★ = above 1 by the criterion, "
              f"Benjamini–Hochberg at 5 % over all {m} points)\n")
        print("| D/d | " + " | ".join(f"φ = {p}" for p in phis) + " |")
        print("|---|" + "---|" * len(phis))
        for ar in ars:
            cells = []
            for p in phis:
                k = (w, ar, p)
                if k not in stats_of or stats_of[k][2] == 0:
                    cells.append("—")
                    continue
                v, e, n = stats_of[k]
                cells.append(f"{v:.2f} ± {e:.2f}{' ★' if found.get(k) else ''}" + ("" if n == 2 else f" ({n} seed)"))
            print(f"| {ar} | " + " | ".join(cells) + " |")
        n_seg = sum(1 for k in keys if k[0] == w and found.get(k))
        n_pts = sum(1 for k in keys if k[0] == w and stats_of[k][2] > 0)
        print(f"\n{n_seg} of {n_pts} points segregate axially.\n")
        print(f"Core share − its random value, seeds pooled (< 0: small grains left the core; — where D/d ≤ 4):\n")
        print("| D/d | " + " | ".join(f"φ = {p}" for p in phis) + " |")
        print("|---|" + "---|" * len(phis))
        for ar in ars:
            cells = []
            for p in phis:
                v, e, n = core_of.get((w, ar, p), (float("nan"), float("nan"), 0))
                cells.append(pm(v, e, "+.4f") if n else "—")
            print(f"| {ar} | " + " | ".join(cells) + " |")
        print()
    print(f"Chance alone: {m} tests at the 3-error rule pass {st.chance_hits(m):.2f} on average.\n")
    cores = [(v, e) for v, e, n in core_of.values() if n and st.finite(v, e)]
    if cores:
        print(f"Core share − its random value, all walls: below 0 at {sum(1 for v, _ in cores if v < 0)} of {len(cores)} "
              f"points with a core, by more than {st.SIGMAS:.0f} errors at "
              f"{sum(1 for v, e in cores if v < -st.SIGMAS * e)}; above by more than {st.SIGMAS:.0f} errors at "
              f"{sum(1 for v, e in cores if v > st.SIGMAS * e)}.\n")
    if paper_runs:
        at_paper_point(con, points, paper_runs)


def at_paper_point(con, points, paper_runs):
    """(phi, D/d) = (0.2, 5): the 0.25 m map against the 1 m pipe of campaign (a), wall by wall."""
    a = by_wall(load_runs(con, paper_runs))
    print(f"At (φ, D/d) = (0.2, 5), the map's pipe against campaign (a)'s ({described(paper_runs)}), seeds pooled:\n")
    print("| wall | VFD / floor, map | VFD / floor, (a) | above 1, map / (a) | core share − random, map | (a) |")
    print("|---|---|---|---|---|---|")
    for (w, ar, p), rs in sorted(points.items()):
        if ar != 5 or abs(p - 0.2) > 1e-9 or w not in a:
            continue
        v1, e1, _ = seed_pooled(rs, lambda r: r.vfd, lambda r: r.vfd_err)
        v2, e2, _ = seed_pooled(a[w], lambda r: r.vfd, lambda r: r.vfd_err)
        c1, ce1, _ = seed_pooled(rs, lambda r: r.core, lambda r: r.core_err)
        c2, ce2, _ = seed_pooled(a[w], lambda r: r.core, lambda r: r.core_err)
        yes = lambda v, e: "yes" if st.finite(v, e) and e > 0 and v - 1 > st.SIGMAS * e else "no"
        print(f"| {wall_name(json.loads(w))} | {pm(v1, e1, '.2f')} | {pm(v2, e2, '.2f')} | {yes(v1, e1)} / {yes(v2, e2)} "
              f"| {pm(c1, ce1, '+.4f')} | {pm(c2, ce2, '+.4f')} |")
    print()
