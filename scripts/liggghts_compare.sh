#!/usr/bin/env bash
# Run a pipeflow reference scene in LIGGGHTS 3.8 (serial, one process, no MPI) and
# report its throughput; the flux time series (time s, q kg/s every 1e-3 s) is left
# in the output directory for a side-by-side comparison with the pipeflow engine.
#
# Usage: scripts/liggghts_compare.sh --scene A|B|C|D --sim-time T [--data FILE]
#          [--from-csv FILE] [--texture-csv FILE] [--grains N] [--seed S] [--out DIR]
#   A: plain pipe D/d=5, phi=0.2      B: helix pitch 0.05 m, D/d=5, phi=0.2
#   D: helix pitch 0.05 m, D/d=5, phi=0.4 (contact-dense)
#   C: plain pipe D/d=8, phi=0.4
#   --data FILE     ready LIGGGHTS data file (else made by tests/liggghts/make_data.py)
#   --from-csv FILE grains' x,y,z,radius[,vx,vy,vz] from a CSV (engine initial.csv),
#                   passed to make_data.py
#   --texture-csv FILE  texture spheres from a CSV (engine texture.csv) instead of the helix
#   --grains N      override N = round(phi*pi R^2 L/(pi d^3/6))
#   --out DIR       output directory (default /tmp/liggghts_runs/SCENE)
# Prints: liggghts scene=A grains=N steps=S loop_seconds=X particle_steps_per_second=Y
# (particle steps count grains only, not texture spheres; loop time is LIGGGHTS'
# "Loop time", i.e. without reading the data and setting up the run.)
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
LDIR="$ROOT/tests/liggghts"
DT=5e-7            # time step (s)
D_GRAIN=2.4e-3     # grain diameter (m)

scene="" simtime="" data="" csv="" tcsv="" grains="" seed=1 out=""
while (($#)); do
  case "$1" in
    --scene) scene="$2"; shift 2;;
    --sim-time) simtime="$2"; shift 2;;
    --data) data="$2"; shift 2;;
    --from-csv) csv="$2"; shift 2;;
    --grains) grains="$2"; shift 2;;
    --seed) seed="$2"; shift 2;;
    --out) out="$2"; shift 2;;
    --texture-csv) tcsv="$2"; shift 2;;
    -h|--help) sed -n '2,18p' "$0"; exit 0;;
    *) echo "liggghts_compare: unknown argument $1" >&2; exit 2;;
  esac
done
[[ -n "$scene" && -n "$simtime" ]] || { echo "need --scene and --sim-time" >&2; exit 2; }
case "$scene" in
  A) aspect=5; phi=0.2; pitch=0;;
  B) aspect=5; phi=0.2; pitch=0.05;;
  C) aspect=8; phi=0.4; pitch=0;;
  D) aspect=5; phi=0.4; pitch=0.05;;
  *) echo "liggghts_compare: scene must be A, B, C or D" >&2; exit 2;;
esac
out="${out:-/tmp/liggghts_runs/$scene}"
mkdir -p "$out"

# Debian packages: liggghts, and numpy/scipy for the data generator (Debian's /usr/bin/python3).
source "$ROOT/scripts/ensure_packages.sh"
ensure_packages liggghts python3-numpy python3-scipy
PY=""
for p in python3 /usr/bin/python3; do
  if "$p" -c "import numpy, scipy" 2>/dev/null; then PY="$p"; break; fi
done

R=$(awk -v a="$aspect" -v d="$D_GRAIN" 'BEGIN{printf "%.9g", a*d/2}')
steps=$(awk -v t="$simtime" -v dt="$DT" 'BEGIN{printf "%d", t/dt + 0.5}')

if [[ -z "$data" ]]; then
  [[ -n "$PY" ]] || { echo "liggghts_compare: need python3 with numpy and scipy" \
                           "(apt-get install python3-numpy python3-scipy)" >&2; exit 1; }
  data="$out/scene_$scene.data"
  gen=(--aspect "$aspect" --phi "$phi" --helix-pitch "$pitch" --seed "$seed" --out "$data")
  [[ -n "$grains" ]] && gen+=(--n "$grains")
  [[ -n "$csv" ]] && gen+=(--from-csv "$csv")
  [[ -n "$tcsv" ]] && gen+=(--texture-csv "$tcsv")
  "$PY" "$LDIR/make_data.py" "${gen[@]}" >&2
fi

flux="$out/flux_$scene.txt"
log="$out/log_$scene.lammps"
(cd "$out" && liggghts -in "$LDIR/pipe.in" -log "$log" -screen none -nocite \
   -var data "$data" -var R "$R" -var steps "$steps" -var flux "$flux" -var dt "$DT")

# "Loop time of X on 1 procs for S steps with N atoms" (N includes texture spheres)
loop=$(awk '/^Loop time of/{print $4}' "$log" | tail -1)
ng=$(awk '/^pipeflow: grains=/{sub("grains=","",$2); print $2}' "$log" | tail -1)
grep -i "warning" "$log" >&2 || true
awk -v s="$scene" -v n="$ng" -v st="$steps" -v t="$loop" 'BEGIN{
  printf "liggghts scene=%s grains=%d steps=%d loop_seconds=%.3f particle_steps_per_second=%.4g\n",
         s, n, st, t, n*st/t }'
echo "flux file: $flux" >&2
