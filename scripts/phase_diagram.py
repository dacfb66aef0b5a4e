#!/usr/bin/env python3
"""A phase diagram with matplotlib from pipeflow.Results.runs() (the example of docs/python.md).

Usage: phase_diagram.py DB --x volume_fraction --y pipe.aspect_ratio [--value mass_flux_mean]
                        [--campaign NAME] --out FIG.png
One cell per grid point coloured by the mean of `value` over its done runs (its seeds), the
points themselves as dots. Needs the module on PYTHONPATH (build/python) and python3-matplotlib.
"""
import argparse

import matplotlib

matplotlib.use("Agg")  # files only: no display needed
import matplotlib.pyplot as plt  # noqa: E402

import pipeflow  # noqa: E402


def main():
    a = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    a.add_argument("db")
    a.add_argument("--x", required=True)
    a.add_argument("--y", required=True)
    a.add_argument("--value", default="mass_flux_mean")
    a.add_argument("--campaign")
    a.add_argument("--out", required=True)
    o = a.parse_args()
    runs = pipeflow.Results(o.db).runs(o.campaign)
    done = runs[runs.state == "done"]
    grid = done.pivot_table(index=o.y, columns=o.x, values=o.value, aggfunc="mean")
    fig, ax = plt.subplots(figsize=(5, 4))
    mesh = ax.pcolormesh(grid.columns, grid.index, grid.to_numpy(), shading="nearest", cmap="viridis")
    ax.scatter(done[o.x], done[o.y], s=8, c="white", edgecolors="black", linewidths=0.5)
    fig.colorbar(mesh, ax=ax, label=o.value)
    ax.set_xlabel(o.x)
    ax.set_ylabel(o.y)
    fig.tight_layout()
    fig.savefig(o.out, dpi=120)
    print(f"{len(done)} done runs, {grid.size} cells: {o.out}")


if __name__ == "__main__":
    main()
