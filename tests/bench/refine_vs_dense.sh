#!/usr/bin/env bash
# Refinement against a dense grid (issue 13 "Measured"; docs/analysis.md "Refinement against a
# dense grid"): the free-fall / held boundary of the monodisperse plain pipe over D/d 3-8 x
# phi 0.10-0.40, located twice:
#   dense:   a uniform grid at spacing h/4 in both axes (h = 1 in D/d, 0.1 in phi): 21 x 13 = 273 runs;
#   refined: the coarse grid at spacing h (6 x 4 = 24 runs), then 2 rounds of refinement by
#            regime_name (its finest points lie on the dense lattice) with max_runs = 35 % of the
#            dense grid's runs less the coarse ones.
# Each campaign runs into its own results file, timed. The boundary of each is the set of dense
# lattice edges whose ends differ in "free fall or not", the refined campaign's ends classified by
# their nearest run in the axes' normalised coordinates (the cells `plot phase` draws); their
# distance is the Hausdorff distance of the two edge sets' midpoints, in units of h/4 per axis.
# Goal: within h/4 (distance <= 1) using at most 35 % of the dense runs. Writes both figures
# (regime, dense grid cells and refined nearest-point cells) and summary.txt into OUT.
#
# Not the paper's L = 1 m, 1 s (about 50 s a run at D/d = 8, phi = 0.4 on one core): the default is
# the quick-start pipe, L = 0.1 m and 0.6 s (transient 0.2 s), where the plain pipe has the same
# kind of boundary (free fall at low phi and large D/d, held flow at high phi and small D/d).
#
# Usage: tests/bench/refine_vs_dense.sh [--length L] [--duration T] [--seeds N] [--threads N] [--out DIR] [--pipeflow BIN] [--plan]
#   --seeds N: N seeds at every point of both campaigns (a replicates block with min = max = N;
#              the refinement still decides from seed 1), each point classed by the majority of
#              its seeds (N odd), so that a single chaotic run does not make an island.
#   --plan: print both campaigns' plans (runs, estimated time) and stop.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
length=0.1 duration=0.6 seeds=1 threads=2 out=/tmp/pipeflow_bench/refine_vs_dense pf="$ROOT/build/pipeflow" plan_only=0
while (($#)); do
  case "$1" in
    --length) length="$2"; shift 2;;
    --duration) duration="$2"; shift 2;;
    --seeds) seeds="$2"; shift 2;;
    --threads) threads="$2"; shift 2;;
    --out) out="$2"; shift 2;;
    --pipeflow) pf="$2"; shift 2;;
    --plan) plan_only=1; shift;;
    -h|--help) sed -n '2,25p' "$0"; exit 0;;
    *) echo "refine_vs_dense: unknown argument $1 (see --help)" >&2; exit 2;;
  esac
done
((seeds >= 1 && seeds % 2 == 1)) || { echo "refine_vs_dense: --seeds must be odd (a majority decides)" >&2; exit 2; }
mkdir -p "$out"
transient=$(python3 -c "print(round($duration / 3, 6))")

# The specs: the same base, the dense grid, the coarse grid with its refine block.
python3 - "$out" "$length" "$duration" "$transient" "$seeds" <<'P'
import json, sys
out, length, duration, transient = sys.argv[1], float(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4])
seeds = int(sys.argv[5])
base = {"species": [{"diameter": 0.0024, "density": 2650, "volume_share": 1.0}],
        "pipe": {"length": length},
        "time": {"dt": "auto", "duration": duration, "transient": transient, "sample_interval": 0.001}}
# Values as the refinement's lattice computes them (base + (next - base) * k / 4), so that the dense
# grid and the refined points are the same doubles, hence the same runs.
def lattice(lo, step, n, sub):
    coarse = [round(lo + step * i, 10) for i in range(n)]
    vals = []
    for i in range(n - 1):
        for k in range(sub):
            vals.append(coarse[i] + (coarse[i + 1] - coarse[i]) * (k / sub))
    vals.append(coarse[-1])
    return coarse, vals
phi_c, phi_d = lattice(0.1, 0.1, 4, 4)
dd_c, dd_d = lattice(3.0, 1.0, 6, 4)
dense = {"name": "dense", "base": base, "grid": {"volume_fraction": phi_d, "pipe.aspect_ratio": dd_d}}
n_dense = len(phi_d) * len(dd_d)
budget = int(0.35 * n_dense) - len(phi_c) * len(dd_c)
refined = {"name": "refined", "base": base, "grid": {"volume_fraction": phi_c, "pipe.aspect_ratio": dd_c},
           "refine": {"axes": ["volume_fraction", "pipe.aspect_ratio"], "by": "regime_name", "rounds": 2,
                      "max_runs": budget}}
if seeds > 1:  # exactly `seeds` seeds a point: min = max, and a target out of reach (the
    # figures then outline every cell as "error target missed")
    for c in (dense, refined):
        c["replicates"] = {"result": "mass_flux_mean", "stderr_rel": 1e-9, "min": seeds, "max": seeds}
json.dump(dense, open(f"{out}/dense.json", "w"), indent=1)
json.dump(refined, open(f"{out}/refined.json", "w"), indent=1)
P

"$pf" plan "$out/refined.json" --db "$out/refined.sqlite" | tee "$out/plan-refined.txt"
"$pf" plan "$out/dense.json" --db "$out/dense.sqlite" | tee "$out/plan-dense.txt"
((plan_only)) && exit 0

timed() {  # timed NAME: runs the campaign NAME, prints its wall time in seconds
  local t0 t1
  t0=$(date +%s.%N)
  "$pf" run "$out/$1.json" --db "$out/$1.sqlite" --threads "$threads" >"$out/$1.log" 2>&1
  t1=$(date +%s.%N)
  python3 -c "print(f'{$t1 - $t0:.1f}')"
}
t_refined=$(timed refined)
t_dense=$(timed dense)

for c in dense refined; do
  "$pf" plot phase --db "$out/$c.sqlite" --x volume_fraction --y pipe.aspect_ratio --metric regime \
    --boundary regime_name --out "$out/$c-regime.png" >/dev/null
done

echo "L = $length m, $duration s simulated (window from $transient s), $seeds seed(s) a point, $threads threads, $(nproc) cores" | tee "$out/summary.txt"
python3 "$ROOT/tests/bench/refine_vs_dense.py" "$out" "$t_dense" "$t_refined" | tee -a "$out/summary.txt"
echo "figures: $out/dense-regime.png $out/refined-regime.png"
