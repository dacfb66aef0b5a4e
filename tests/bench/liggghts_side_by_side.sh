#!/usr/bin/env bash
# Side-by-side flow comparison of pipeflow and LIGGGHTS 3.8 from one identical initial state.
#
# Usage: tests/bench/liggghts_side_by_side.sh [--scenes "A B"] [--sim-time T] [--seeds "1"]
#          [--out DIR] [--pipeflow BIN] [--reuse]
#   --scenes LIST   scene letters (default "A B"; C is optional and ~5x costlier)
#                   A: campaigns/scenes/plain-D5-phi0.2.json   B: helix50-D5-phi0.2.json
#                   C: plain-D8-phi0.4.json
#   --sim-time T    simulated seconds of each run (default 0.2)
#   --seeds LIST    initial.seed values (default "1"); e.g. --seeds "1 2 3" gives an
#                   ensemble spread of q(T) for both codes (the fair test of a chaotic flow)
#   --out DIR       output directory (default /tmp/pipeflow_bench/side_by_side)
#   --pipeflow BIN  engine binary (default build/pipeflow)
#   --reuse         keep finished runs found in DIR (redo only the comparison and report)
# For every scene and seed:
#   1. pipeflow simulate SCENE --set contact_model=liggghts-hertz --set time.dt=5e-7
#      --set time.duration=T --set time.transient=0 --set initial.seed=N --out DIR/S-seedN/pipeflow
#   2. the engine's initial state (initial.csv: x,y,z,radius,vx,vy,vz; no spin) and texture
#      (texture.csv) -> LIGGGHTS data file (tests/liggghts/make_data.py --from-csv
#      --texture-csv), run by scripts/liggghts_compare.sh (tests/liggghts/pipe.in) for T
#   3. tests/bench/flux_compare.py: DIR/S-seedN/q.csv (time,q_pipeflow,q_liggghts,q_freefall
#      every 1e-3 s) and DIR/S-seedN/compare.json
# Finally DIR/report.md (also printed): q at 0.05/0.1/0.15/0.2 s of both codes and the
# free-fall reference M g t / L, the mean relative difference, the signed bias of the
# time-averaged flux, when the trajectories part, and the ensemble over seeds.
# Expected agreement: the same contact law and the same initial state, but floating-point
# round-off differs (summation order, neighbour lists), and a dense granular flow is chaotic:
# differences grow exponentially from 1e-16. In the free-fall phase (few contacts) q(t) agrees
# to <1e-4; once collisions dominate the two runs are independent realisations, and only the
# ensemble statistics (mean over seeds, time averages) should agree, within their spread.
# Debian packages: liggghts, python3-numpy, python3-scipy (installed with apt-get if missing).
# Runs are sequential (one core each): about 1 min per A pair and 1.3 min per B pair at
# T = 0.2 s on a 2-core Xeon (pipeflow ~25 s, LIGGGHTS ~35-50 s).
set -euo pipefail
# shellcheck source=tests/bench/bench_common.sh
source "$(dirname "${BASH_SOURCE[0]}")/bench_common.sh"
ROOT="$BENCH_ROOT"

scenes="A B" simtime=0.2 seeds="1" out=/tmp/pipeflow_bench/side_by_side
pf="$ROOT/build/pipeflow" reuse=0
while (($#)); do
  case "$1" in
    --scenes) scenes="$2"; shift 2;;
    --sim-time) simtime="$2"; shift 2;;
    --seeds) seeds="$2"; shift 2;;
    --out) out="$2"; shift 2;;
    --pipeflow) pf="$2"; shift 2;;
    --reuse) reuse=1; shift;;
    -h|--help) sed -n '2,33p' "$0"; exit 0;;
    *) echo "liggghts_side_by_side: unknown argument $1 (see --help)" >&2; exit 2;;
  esac
done
[[ -x "$pf" ]] || { echo "no pipeflow binary at $pf (cmake --build $ROOT/build -j2)" >&2; exit 1; }
ensure_deps
mkdir -p "$out"

run_pair() {  # scene letter, scene file, seed, run dir
  local s="$1" sf="$2" seed="$3" run="$4"
  echo "== $s seed $seed: pipeflow (liggghts-hertz, dt $BENCH_DT, T $simtime s)" >&2
  rm -rf "$run/pipeflow" "$run/liggghts"
  "$pf" simulate "$sf" --json --out "$run/pipeflow" --quiet \
    --set contact_model=liggghts-hertz --set time.dt="$BENCH_DT" \
    --set time.duration="$simtime" --set time.transient=0 \
    --set time.sample_interval=0.001 --set initial.seed="$seed" > "$run/pipeflow.json"
  echo "   pipeflow: $(json_num "$run/pipeflow/summary.json" wall_seconds) s stepping," \
       "$(json_num "$run/pipeflow/summary.json" particle_steps_per_second) particle-steps/s" >&2
  echo "== $s seed $seed: LIGGGHTS from the engine's initial state" >&2
  "$ROOT/scripts/liggghts_compare.sh" --scene "$s" --sim-time "$simtime" --seed "$seed" \
    --from-csv "$run/pipeflow/initial.csv" --texture-csv "$run/pipeflow/texture.csv" \
    --out "$run/liggghts" > "$run/liggghts.txt"
  cat "$run/liggghts.txt" >&2
}

jsons=()
for s in $scenes; do
  sf="$(scene_file "$s")"
  for seed in $seeds; do
    run="$out/$s-seed$seed"
    mkdir -p "$run"
    if ((reuse)) && [[ -f "$run/pipeflow/summary.json" && -f "$run/liggghts/flux_$s.txt" ]]; then
      echo "== $s seed $seed: reusing the runs in $run" >&2
    else
      run_pair "$s" "$sf" "$seed" "$run"
    fi
    "$PY" "$ROOT/tests/bench/flux_compare.py" pair --pipeflow-dir "$run/pipeflow" \
      --liggghts-flux "$run/liggghts/flux_$s.txt" --scene "$s" --seed "$seed" \
      --csv "$run/q.csv" --json "$run/compare.json" >&2
    jsons+=("$run/compare.json")
  done
done

{
  echo "# pipeflow vs LIGGGHTS 3.8, same initial state (contact_model=liggghts-hertz, dt $BENCH_DT s)"
  echo
  echo "Machine: $(nproc) cores, $(lscpu | sed -n 's/^Model name: *//p' | head -1);" \
       "pipeflow $(git -C "$ROOT" rev-parse --short HEAD 2>/dev/null || echo '?')" \
       "(binary $(date -r "$pf" '+%F %T'), md5 $(md5sum < "$pf" | cut -c1-12));" \
       "$(cd "$out" && liggghts -log none -h 2>/dev/null | sed -n 's/^LIGGGHTS (Version \(.*\), compiled.*/\1/p' | head -1)"
  echo
  "$PY" "$ROOT/tests/bench/flux_compare.py" report "${jsons[@]}"
  echo
  echo "q.csv per run (time,q_pipeflow,q_liggghts,q_freefall): $out/<scene>-seed<N>/q.csv"
} | tee "$out/report.md"
