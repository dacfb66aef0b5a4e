#!/usr/bin/env python3
"""Issue 28 benchmarks (docs/performance.md, "Issue 28"): the Python layer against the CLI on the
same scene, and ParaView snapshots every N steps against none. Not a test: it prints medians.

Usage: tests/bench/python_vtk.py [--runs R] [--scene FILE] [--every N ...] [BUILD_DIR]
  BUILD_DIR  the build folder (default build): its pipeflow binary and python/ package
  --runs R   runs of each configuration, alternating (default 5); medians reported
  --scene    the scene (default campaigns/scenes/quickstart.json: 2 species, helix, dt 5e-7 s)
  --every    snapshot intervals in steps (default 100 1000 10000)
Measures, per configuration: the wall time of the whole process (start, import, run, files) and
the stepping time the summary reports (wall_seconds). The machine should be otherwise idle.
"""
import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def timed(cmd, env=None):
    t0 = time.perf_counter()
    p = subprocess.run(cmd, capture_output=True, text=True, env=env)
    wall = time.perf_counter() - t0
    if p.returncode != 0:
        sys.exit(f"{' '.join(cmd)}: exit {p.returncode}\n{p.stderr}")
    return wall, json.loads(p.stdout)


def main():
    a = argparse.ArgumentParser()
    a.add_argument("build", nargs="?", default=os.path.join(ROOT, "build"))
    a.add_argument("--runs", type=int, default=5)
    a.add_argument("--scene", default=os.path.join(ROOT, "campaigns/scenes/quickstart.json"))
    a.add_argument("--every", type=int, nargs="+", default=[100, 1000, 10000])
    o = a.parse_args()
    bin_ = os.path.join(o.build, "pipeflow")
    env = dict(os.environ, PYTHONPATH=os.path.join(o.build, "python"))
    tmp = tempfile.mkdtemp(prefix="pipeflow_bench_")
    py = ("import json, sys, pipeflow; r = pipeflow.simulate(sys.argv[1]); "
          "print(json.dumps({'wall_seconds': r['summary']['wall_seconds'], 'steps': r['summary']['steps'], "
          "'particles': r['summary']['particles']}))")
    imp = "import json, pipeflow; print(json.dumps({'wall_seconds': 0}))"
    configs = {"cli": [bin_, "simulate", o.scene, "--json", "--quiet"],
               "python": ["/usr/bin/python3", "-c", py, o.scene],
               "python: import pipeflow only": ["/usr/bin/python3", "-c", imp],
               "cli --out": [bin_, "simulate", o.scene, "--json", "--quiet", "--out", f"{tmp}/none"]}
    for n in o.every:
        configs[f"cli --out --vtk-every {n}"] = [bin_, "simulate", o.scene, "--json", "--quiet", "--out", f"{tmp}/v{n}",
                                                 "--vtk-every", str(n)]
    results = {k: [] for k in configs}
    info = {}
    for _ in range(o.runs):
        for k, cmd in configs.items():
            wall, summary = timed(cmd, env)
            results[k].append((wall, summary["wall_seconds"]))
            info = summary if "steps" in summary else info
    print(f"scene {o.scene}: {info['particles']} grains, {info['steps']} steps; medians of {o.runs} runs")
    print(f"{'configuration':32s} {'process [s]':>12s} {'stepping [s]':>13s} {'process / cli':>14s}")
    base = statistics.median(w for w, _ in results["cli"])
    for k, v in results.items():
        w = statistics.median(x for x, _ in v)
        s = statistics.median(x for _, x in v)
        print(f"{k:32s} {w:12.3f} {s:13.3f} {w / base:14.3f}")
    for n in o.every:
        files = [f for f in os.listdir(f"{tmp}/v{n}/vtk") if f.endswith(".vtp")]
        size = sum(os.path.getsize(f"{tmp}/v{n}/vtk/{f}") for f in files)
        print(f"--vtk-every {n}: {len(files)} files, {size / 1e6:.1f} MB")
    shutil.rmtree(tmp)


if __name__ == "__main__":
    main()
