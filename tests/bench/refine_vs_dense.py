#!/usr/bin/env python3
"""The comparison of tests/bench/refine_vs_dense.sh, on its two results files (re-runnable alone).
Usage: refine_vs_dense.py OUT DENSE_WALL_SECONDS REFINED_WALL_SECONDS"""
import sqlite3, sys
out, t_dense, t_refined = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])
def points(name):  # [(phi, D/d, free fall?)] per point, by the majority of its seeds; and the runs
    c = sqlite3.connect(f"{out}/{name}.sqlite")
    rows = c.execute(
        "SELECT json_extract(cr.grid_json, '$.volume_fraction'), json_extract(cr.grid_json, '$.\"pipe.aspect_ratio\"'), "
        "(SELECT value FROM results AS res WHERE res.run_id = cr.run_id AND res.name = 'regime') "
        "FROM campaign_runs AS cr JOIN runs AS r USING (run_id) WHERE r.state = 'done'").fetchall()
    votes = {}
    for p, d, g in rows:
        if g is not None:
            votes.setdefault((float(p), float(d)), []).append(int(round(g)) == 3)
    return [(p, d, 2 * sum(v) > len(v)) for (p, d), v in votes.items()], len(rows)
(dense, runs_dense), (refined, runs_refined) = points("dense"), points("refined")
phis = sorted({p for p, _, _ in dense}); dds = sorted({d for _, d, _ in dense})
free = {(p, d): f for p, d, f in dense}
span_p, span_d = phis[-1] - phis[0], dds[-1] - dds[0]
def nearest(p, d):  # the refined run whose cell holds (p, d): normalised coordinates
    best = min(refined, key=lambda r: ((r[0] - p) / span_p) ** 2 + ((r[1] - d) / span_d) ** 2)
    return best[2]
def edges(cls):  # midpoints (in lattice steps) of the lattice edges whose ends differ
    m = []
    for i, p in enumerate(phis):
        for j, d in enumerate(dds):
            for di, dj in ((1, 0), (0, 1)):
                if i + di < len(phis) and j + dj < len(dds):
                    a, b = cls(i, j), cls(i + di, j + dj)
                    if a is not None and b is not None and a != b:
                        m.append((i + di / 2, j + dj / 2))
    return m
ref = edges(lambda i, j: free.get((phis[i], dds[j])))
ours = edges(lambda i, j: nearest(phis[i], dds[j]))
def directed(a, b):
    return max((min(max(abs(x - u), abs(y - v)) for u, v in b) for x, y in a), default=0.0)
h = max(directed(ref, ours), directed(ours, ref)) if ref and ours else float("inf")
print(f"dense:   {len(dense)} points, {runs_dense} runs, {t_dense:.0f} s wall, {len(ref)} boundary edges")
print(f"refined: {len(refined)} points, {runs_refined} runs ({100 * runs_refined / runs_dense:.1f} % of dense), "
      f"{t_refined:.0f} s wall, {len(ours)} boundary edges")
print(f"boundary distance (Hausdorff, max norm, in h/4 steps): {h:.1f}  (goal <= 1: {'met' if h <= 1 else 'missed'})")
near = lambda a, b: sum(1 for x, y in a if min(max(abs(x - u), abs(y - v)) for u, v in b) <= 1) if b else 0
print(f"dense boundary edges within h/4 of the refined boundary: {near(ref, ours)} of {len(ref)}; "
      f"refined boundary edges within h/4 of the dense one: {near(ours, ref)} of {len(ours)}")
agree = sum(1 for i in range(len(phis)) for j in range(len(dds))
            if free.get((phis[i], dds[j])) is not None and nearest(phis[i], dds[j]) == free[(phis[i], dds[j])])
print(f"lattice points whose nearest refined run has the dense run's class: {agree} of {len(dense)}")
