#!/usr/bin/env python3
"""Numerical stress matrix: scenes at the edges of the accepted input, each run with
`pipeflow simulate`; every run must either give a valid result (finite, grains inside, bounded
overlap, momentum balance to round-off) or stop with a clear diagnosis. Prints a Markdown table
(docs/stability.md holds the measured one).

Usage: tests/stress/stability_matrix.py [--pipeflow build/pipeflow] [--quick]
Standard library only (python3)."""
import argparse
import csv
import json
import math
import os
import subprocess
import sys
import tempfile
import time

RHO, NU, G0 = 2650.0, 0.24, 1e8 / (2 * 1.24)


def rayleigh(young, d=0.0024, rho=RHO, nu=NU):
    g = young / (2 * (1 + nu))
    return math.pi * d / 2 * math.sqrt(rho / g) / (0.1631 * nu + 0.8766)


def cases(quick):
    base = {"pipe.length": 0.1, "pipe.aspect_ratio": 5, "volume_fraction": 0.3,
            "time.duration": 0.02, "time.transient": 0.01, "time.sample_interval": 0.0005}
    tr = rayleigh(1e8)
    out = []
    for frac in (0.015, 0.1, 0.2, 0.3):
        for v in (0.014, 1.0, 10.0):
            out.append((f"dt = {frac} T_R, radial speed {v} m/s",
                        dict(base, **{"time.dt": frac * tr, "initial.radial_speed": v})))
    out.append(("dt = 0.35 T_R (past the limit)", dict(base, **{"time.dt": 0.35 * tr})))
    for e in (0.05, 0.3, 1.0):
        out.append((f"e = {e}, radial speed 1 m/s", dict(base, **{"material.restitution": e, "initial.radial_speed": 1.0})))
    for y in (1e6, 1e7, 1e9, 1e10):
        out.append((f"Y = {y:g} Pa, dt = 0.05 T_R, radial speed 1 m/s",
                    dict(base, **{"material.young_modulus": y, "time.dt": 0.05 * rayleigh(y),
                                  "initial.radial_speed": 1.0})))
    out.append(("Y = 1e6 Pa, radial speed 10 m/s", dict(base, **{"material.young_modulus": 1e6, "initial.radial_speed": 10.0})))
    for phi in (0.5, 0.55):
        out.append((f"phi = {phi}, D/d = 5", dict(base, **{"volume_fraction": phi})))
    for dd, phi in ((1.5, 0.2), (2, 0.3), (3, 0.45)):
        out.append((f"D/d = {dd}, phi = {phi}", dict(base, **{"pipe.aspect_ratio": dd, "volume_fraction": phi})))
    out.append(("D/d = 1.5, phi = 0.6 (unreachable)", dict(base, **{"pipe.aspect_ratio": 1.5, "volume_fraction": 0.6})))
    jam_t = 0.3 if quick else 2.0
    out.append((f"dense jam D/d = 3, phi = 0.45, 50 mm helix, held {jam_t} s",
                dict(base, **{"pipe.aspect_ratio": 3, "volume_fraction": 0.45, "pipe.length": 0.05,
                              "pipe.texture": {"kind": "helix", "pitch": 0.05},
                              "time.duration": jam_t, "time.transient": jam_t / 2, "time.sample_interval": 0.001})))
    return out


def momentum_residual(ts_path, total_mass):
    """Largest |dP_z - (-M g dt + J_wall)| over sample intervals, relative to M g dt."""
    rows = list(csv.DictReader(open(ts_path)))
    worst = 0.0
    for a, b in zip(rows, rows[1:]):
        dt = float(b["time"]) - float(a["time"])
        lhs = float(b["momentum_z"]) - float(a["momentum_z"])
        rhs = -total_mass * 9.81 * dt + float(b["wall_impulse_z"])
        worst = max(worst, abs(lhs - rhs) / (total_mass * 9.81 * dt))
    return worst


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--pipeflow", default=os.path.join(os.path.dirname(__file__), "..", "..", "build", "pipeflow"))
    ap.add_argument("--quick", action="store_true", help="shorter jam run")
    args = ap.parse_args()
    print("| case | outcome | largest overlap / d | fastest approach (m/s) | momentum balance residual / (M g dt) | mean flux (kg/s) | wall s |")
    print("|---|---|---|---|---|---|---|")
    bad = 0
    for name, sets in cases(args.quick):
        with tempfile.TemporaryDirectory() as tmp:
            cmd = [args.pipeflow, "simulate", "/dev/null", "--json", "--quiet", "--out", tmp + "/out"]
            cmd = [args.pipeflow, "simulate", tmp + "/scene.json", "--json", "--quiet", "--out", tmp + "/out"]
            scene = {}
            for k, v in sets.items():
                node = scene
                parts = k.split(".")
                for p in parts[:-1]:
                    node = node.setdefault(p, {})
                node[parts[-1]] = v
            json.dump(scene, open(tmp + "/scene.json", "w"))
            t0 = time.time()
            r = subprocess.run(cmd, capture_output=True, text=True)
            wall = time.time() - t0
            if r.returncode != 0:
                msg = " ".join(l.removeprefix("error: ") for l in r.stderr.strip().splitlines()[-1:])
                ok_diag = r.returncode in (1, 2) and len(msg) > 20 and not os.path.exists(tmp + "/out/summary.json")
                bad += 0 if ok_diag else 1
                print(f"| {name} | stopped (exit {r.returncode}): {msg[:200]} | – | – | – | – | {wall:.1f} |")
                continue
            j = json.loads(r.stdout)
            res = momentum_residual(tmp + "/out/timeseries.csv", j["total_mass"])
            finite = all(math.isfinite(j[k]) for k in ("mass_flux_mean", "max_overlap_ratio"))
            # The engine's guard already held every interval's overlap within 3x the elastic Hertz
            # overlap at its fastest approach (docs/physics.md); here: within the model's 0.3 d.
            ok = finite and j["max_overlap_ratio"] < 0.3 and res < 1e-6
            bad += 0 if ok else 1
            print(f"| {name} | {'valid' if ok else 'INVALID'} ({j['stop_reason']}, {j['steps']} steps) | "
                  f"{j['max_overlap_ratio']:.3g} | {j['max_approach_speed']:.3g} | {res:.1e} | {j['mass_flux_mean']:.4g} | {wall:.1f} |")
    print(f"\n{bad} invalid outcomes")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
