#!/usr/bin/env python3
"""Write a LIGGGHTS read_data file (atom_style granular) for a pipeflow scene.

All quantities SI.  Pipe: axis = z, radius R = aspect*d/2, periodic length L,
z in [0, L).  Atom type 1 = grains, type 2 = helix texture spheres (frozen by
pipe.in).  The box is x,y in [-R-d, R+d] (fixed boundaries, the pipe wall is a
fix wall/gran zcylinder) and z in [0, L] (periodic).

Grains: either random (uniform in the cylinder of radius R-r, then a simple
overlap relaxation that pushes overlapping pairs apart) or read from a CSV
(--from-csv FILE, header with at least x,y,z,radius; optional vx,vy,vz columns;
without a header the columns are x,y,z,radius).  Velocities: v_x, v_y uniform in
[-vxy, vxy], v_z = 0, no spin (unless the CSV gives vx,vy,vz).

Texture (--helix-pitch LAMBDA > 0): one-start helix of spheres of diameter d
with centres on the wall (radius R): N_tex = round((L/lambda)*sqrt((2 pi R)^2
+ lambda^2) / d), sphere k at z_k = L k / N_tex, theta_k = 2 pi z_k / lambda
(the engine's formula; the engine rounds L/lambda to whole turns).  Or read
the texture from a CSV (--texture-csv FILE, header x,y,z,radius: the engine's
texture.csv from `pipeflow simulate --out`); this overrides --helix-pitch and
is what liggghts_side_by_side.sh uses, so both codes see identical spheres.

Needs python3 with numpy and scipy (Debian: python3-numpy python3-scipy).

Example:  make_data.py --aspect 5 --phi 0.2 --helix-pitch 0.05 --out B.data
"""
import argparse
import math
import sys

import numpy as np
from scipy.spatial import cKDTree


def texture(R, L, d, pitch):
    """Helix texture sphere centres (N_tex x 3)."""
    if pitch <= 0:
        return np.zeros((0, 3))
    arc = (L / pitch) * math.sqrt((2 * math.pi * R) ** 2 + pitch ** 2)
    n = int(round(arc / d))
    z = L * np.arange(n) / n
    th = 2 * math.pi * z / pitch
    return np.column_stack([R * np.cos(th), R * np.sin(th), z])


def pairs_periodic_z(pos, cut, L, span):
    """Index pairs (i<j) closer than cut, periodic in z only.
    cKDTree's boxsize is periodic in every axis, so x,y get a box (10*span)
    much larger than the pipe: no wrap can happen there."""
    big = 10.0 * span
    p = pos.copy()
    p[:, 0] += big / 2
    p[:, 1] += big / 2
    p[:, 2] %= L
    tree = cKDTree(p, boxsize=[big, big, L])
    return tree.query_pairs(cut, output_type="ndarray")


def relax(grains, tex, R, L, r, rng, max_iter=20000):
    """Push overlapping spheres apart until no pair is closer than 2r*(1+1e-4).
    Pairs closer than 2r*(1+1e-3) are pushed to that distance (the hysteresis
    between the two makes the iteration finish).  Texture spheres (tex) do not
    move; grains stay within radius R - r."""
    d = 2 * r
    target = d * (1 + 1e-3)          # push-apart distance
    accept = d * (1 + 1e-4)          # done when every pair is at least this far
    rmax = R - r
    ng = len(grains)
    allpos = np.vstack([grains, tex])
    movable = np.arange(len(allpos)) < ng
    for it in range(max_iter):
        pr = pairs_periodic_z(allpos, target, L, 2 * R + 2 * d)
        pr = pr[movable[pr[:, 0]] | movable[pr[:, 1]]] if len(pr) else pr
        dv = allpos[pr[:, 0]] - allpos[pr[:, 1]]
        dv[:, 2] -= L * np.round(dv[:, 2] / L)       # minimum image in z
        dist = np.linalg.norm(dv, axis=1)
        if len(pr) == 0 or dist.min() >= accept:
            return allpos[:ng], it
        i, j = pr[:, 0], pr[:, 1]
        small = dist < 1e-12
        if small.any():                                # coincident: random direction
            dv[small] = rng.normal(size=(small.sum(), 3))
            dist[small] = np.linalg.norm(dv[small], axis=1)
        n = dv / dist[:, None]
        ov = target - dist
        # share of the correction each side takes: 1/2 if both movable, else 1
        mi, mj = movable[i], movable[j]
        wi = np.where(mj, 0.5, 1.0) * mi
        wj = np.where(mi, 0.5, 1.0) * mj
        disp = np.zeros_like(allpos)
        # slight over-relaxation (0.6 instead of 0.5) speeds convergence
        np.add.at(disp, i, (1.2 * wi * ov)[:, None] * n)
        np.add.at(disp, j, -(1.2 * wj * ov)[:, None] * n)
        allpos[:ng] += disp[:ng]
        # keep centres inside radius R - r, wrap z
        g = allpos[:ng]
        rho = np.hypot(g[:, 0], g[:, 1])
        out = rho > rmax
        g[out, 0] *= rmax / rho[out]
        g[out, 1] *= rmax / rho[out]
        g[:, 2] %= L
    sys.exit("make_data: overlap relaxation did not converge (phi too high?)")


def random_grains(n, R, L, r, rng):
    """n centres uniform in the cylinder of radius R - r, z in [0, L)."""
    rmax = R - r
    rho = rmax * np.sqrt(rng.random(n))
    th = 2 * math.pi * rng.random(n)
    z = L * rng.random(n)
    return np.column_stack([rho * np.cos(th), rho * np.sin(th), z])


def read_csv(path):
    """Return (pos Nx3, radius N, vel Nx3 or None) from a CSV file."""
    with open(path) as f:
        first = f.readline()
    try:
        [float(t) for t in first.split(",")]
        has_header = False
    except ValueError:
        has_header = True
    if has_header:
        a = np.genfromtxt(path, delimiter=",", names=True)
        names = [s.lower() for s in a.dtype.names]
        col = {k: a.dtype.names[names.index(k)] for k in names}
        pos = np.column_stack([a[col["x"]], a[col["y"]], a[col["z"]]])
        rad = np.asarray(a[col["radius"]], dtype=float)
        vel = None
        if all(k in col for k in ("vx", "vy", "vz")):
            vel = np.column_stack([a[col["vx"]], a[col["vy"]], a[col["vz"]]])
    else:
        a = np.loadtxt(path, delimiter=",", ndmin=2)
        pos, rad, vel = a[:, 0:3], a[:, 3], None
    return pos, rad, vel


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--aspect", type=float, required=True, help="D/d")
    ap.add_argument("--phi", type=float, default=0.2, help="volume fraction")
    ap.add_argument("--n", type=int, default=0,
                    help="number of grains (default round(phi*pi R^2 L/(pi d^3/6)))")
    ap.add_argument("--d", type=float, default=2.4e-3, help="grain diameter (m)")
    ap.add_argument("--rho", type=float, default=2650.0, help="density (kg/m^3)")
    ap.add_argument("--L", type=float, default=1.0, help="pipe length (m)")
    ap.add_argument("--helix-pitch", type=float, default=0.0, help="0 = no texture")
    ap.add_argument("--vxy", type=float, default=0.014, help="|v_x|,|v_y| bound (m/s)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--from-csv", metavar="FILE", help="grains from CSV x,y,z,radius")
    ap.add_argument("--texture-csv", metavar="FILE",
                    help="texture spheres from CSV x,y,z,radius (overrides --helix-pitch)")
    ap.add_argument("--out", required=True, help="data file to write")
    a = ap.parse_args()

    rng = np.random.default_rng(a.seed)
    r = a.d / 2
    R = a.aspect * a.d / 2
    tex = texture(R, a.L, a.d, a.helix_pitch)
    tex_d = np.full(len(tex), a.d)
    if a.texture_csv:
        with open(a.texture_csv) as f:
            rows = sum(1 for line in f if line.strip())
        if rows <= 1:                         # header only (or empty): no texture
            tex, tex_d = np.zeros((0, 3)), np.zeros(0)
        else:
            tpos, trad, _ = read_csv(a.texture_csv)
            tex = np.asarray(tpos, dtype=float).reshape(-1, 3)
            tex[:, 2] %= a.L
            tex_d = 2 * np.asarray(trad, dtype=float).reshape(-1)

    if a.from_csv:
        pos, rad, vel = read_csv(a.from_csv)
        pos[:, 2] %= a.L                      # engine z origin assumed 0
        n = len(pos)
        it = 0
    else:
        n = a.n or int(round(a.phi * math.pi * R * R * a.L / (math.pi * a.d ** 3 / 6)))
        pos, it = relax(random_grains(n, R, a.L, r, rng), tex, R, a.L, r, rng)
        rad = np.full(n, r)
        vel = None
    if vel is None:
        vel = np.column_stack([rng.uniform(-a.vxy, a.vxy, n),
                               rng.uniform(-a.vxy, a.vxy, n), np.zeros(n)])

    h = R + a.d                               # box half-width in x,y
    with open(a.out, "w") as f:
        f.write(f"LIGGGHTS data: pipeflow D/d={a.aspect:g} grains={n} texture={len(tex)} "
                f"pitch={a.helix_pitch:g} seed={a.seed}"
                f"{' texture-csv' if a.texture_csv else ''} (SI units)\n\n")
        f.write(f"{n + len(tex)} atoms\n2 atom types\n\n")
        f.write(f"{-h:.9g} {h:.9g} xlo xhi\n{-h:.9g} {h:.9g} ylo yhi\n"
                f"0 {a.L:.9g} zlo zhi\n\nAtoms\n\n")
        # atom_style granular: atom-ID atom-type diameter density x y z
        for k in range(n):
            f.write(f"{k + 1} 1 {2 * rad[k]:.9g} {a.rho:.9g} "
                    f"{pos[k, 0]:.17g} {pos[k, 1]:.17g} {pos[k, 2]:.17g}\n")
        for k in range(len(tex)):
            f.write(f"{n + k + 1} 2 {tex_d[k]:.9g} {a.rho:.9g} "
                    f"{tex[k, 0]:.17g} {tex[k, 1]:.17g} {tex[k, 2]:.17g}\n")
        # Velocities: atom-ID vx vy vz wx wy wz
        f.write("\nVelocities\n\n")
        for k in range(n):
            f.write(f"{k + 1} {vel[k, 0]:.17g} {vel[k, 1]:.17g} {vel[k, 2]:.17g} 0 0 0\n")
        for k in range(len(tex)):
            f.write(f"{n + k + 1} 0 0 0 0 0 0\n")
    print(f"make_data: wrote {a.out}: grains={n} texture={len(tex)} R={R:g} "
          f"relax_iterations={it}")


if __name__ == "__main__":
    main()
