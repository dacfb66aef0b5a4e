#!/usr/bin/env bash
# Long runs that stay accurate (issue 12, part 2): the 5 s binary run in a plain pipe (2.4 mm +
# 1.8 mm, equal solid volumes, D/d = 5, phi = 0.2, L = 1 m) with "dt": "adaptive". A benchmark,
# not a test: about 5 min on one core.
#
# Usage: tests/bench/long_free_fall.sh [--out DIR] [--pipeflow BIN] [--duration T] [--also-auto]
#   --also-auto   also run the same scene with "dt": "auto" (the fixed step of the auto rule)
# Prints: how each run ended (it must be "duration"), steps, the smallest/largest step, the fastest
# approach speed, the largest overlap against the guard's limit at that speed; the free-fall check
# (mass flux against M g t / L while no grain has touched the wall yet: pair forces cancel, so the
# flux is exact to round-off there, the free-fall test's 1e-10 relative; after the first wall
# contact the ratio shows how far the wall's friction holds the flow back); and the restitution
# error of a head-on impact of two small grains at the run's fastest approach speed with the run's
# smallest step, against dt = 1e-8 s (`pipeflow collide`).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
out=/tmp/pipeflow_bench/long_free_fall pf="$ROOT/build/pipeflow" duration=5 also_auto=0
while (($#)); do
  case "$1" in
    --out) out="$2"; shift 2;;
    --pipeflow) pf="$2"; shift 2;;
    --duration) duration="$2"; shift 2;;
    --also-auto) also_auto=1; shift;;
    -h|--help) sed -n '2,14p' "$0"; exit 0;;
    *) echo "long_free_fall: unknown argument $1 (see --help)" >&2; exit 2;;
  esac
done
mkdir -p "$out"
scene() {  # scene DT
  cat <<JSON
{"species": [{"diameter": 0.0024, "density": 2650, "volume_share": 0.5},
             {"diameter": 0.0018, "density": 2650, "volume_share": 0.5}],
 "volume_fraction": 0.2, "pipe": {"length": 1.0, "aspect_ratio": 5},
 "time": {"dt": $1, "duration": $duration, "transient": 1.0, "sample_interval": 0.005}}
JSON
}
modes=(adaptive)
((also_auto)) && modes+=(auto)
for mode in "${modes[@]}"; do
  scene "\"$mode\"" > "$out/scene-$mode.json"
  echo "== dt $mode: $pf simulate $out/scene-$mode.json --out $out/$mode"
  t0=$(date +%s.%N)
  "$pf" simulate "$out/scene-$mode.json" --out "$out/$mode" --quiet --json > "$out/$mode.json" 2> "$out/$mode.err" \
    || { echo "   stopped (exit $?): $(tail -1 "$out/$mode.err")"; continue; }
  t1=$(date +%s.%N)
  python3 - "$out/$mode" "$(python3 -c "print($t1 - $t0)")" "$pf" <<'PY'
import csv, json, subprocess, sys
d, wall, pf = sys.argv[1], float(sys.argv[2]), sys.argv[3]
s = json.load(open(f"{d}/summary.json"))
rows = list(csv.DictReader(open(f"{d}/timeseries.csv")))
ons = list(csv.DictReader(open(f"{d}/onsets.csv")))
M, L, g = s["total_mass"], 1.0, 9.81
print(f"   ended: {s['stop_reason']} at t = {s['sim_time']:.4g} s, {s['steps']} steps, wall {wall:.0f} s "
      f"({s['particle_steps_per_second']:.3g} particle-steps/s), {s['particles']} grains")
print(f"   step {s['dt']:.4g} ... {s['dt_max']:.4g} s, fastest approach {s['max_approach_speed']:.3g} m/s, "
      f"largest overlap {s['max_overlap_ratio']:.4g} d")
# Free fall: rows before the first wall contact of any grain.
first_wall = next((float(o["time"]) for o in ons
                   if any(float(v) > 0 for k, v in o.items() if k.startswith("onsets_wall"))), None)
free = [r for r in rows if first_wall is None or float(r["time"]) < first_wall]
worst = max((abs(float(r["mass_flux"]) / (M * g * float(r["time"]) / L) - 1) for r in free), default=float("nan"))
print(f"   free fall until the first wall contact (t = {first_wall} s, {len(free)} samples): "
      f"max |q / (M g t / L) - 1| = {worst:.2e} (free-fall test: 1e-10)")
# Momentum balance at every sample: q = (M g t - J_wall(t)) / L with J_wall the wall's impulse on
# the grains along z summed over the samples (exact to round-off if nothing is lost: stability.md).
J, worst_mb = 0.0, 0.0
for r in rows:
    J += float(r["wall_impulse_z"])
    t = float(r["time"])
    worst_mb = max(worst_mb, abs(float(r["mass_flux"]) - (M * g * t - J) / L) / (M * g * t / L))
print(f"   momentum balance q = (M g t - J_wall) / L over all {len(rows)} samples: max residual / (M g t / L) = {worst_mb:.1e}")
for t in (0.5, 1, 2, 3, 4, 5):
    r = min(rows, key=lambda r: abs(float(r["time"]) - t))
    if abs(float(r["time"]) - t) < 1e-6:
        print(f"   t = {t} s: q = {float(r['mass_flux']):.5g} kg/s, q / (M g t / L) = "
              f"{float(r['mass_flux']) / (M * g * t / L):.5f}")
v = s["max_approach_speed"]
def e(dt):
    out = subprocess.run([pf, "collide", "--set", 'species=[{"diameter":0.0018}]', "--speed", str(v),
                          "--dt", str(dt), "--json"], capture_output=True, text=True, check=True).stdout
    return json.loads(out)["normal_restitution"]
if v > 0:
    e_run, e_ref = e(s["dt"]), e(1e-8)
    print(f"   restitution at the fastest approach ({v:.3g} m/s, 1.8 mm pair): e = {e_run:.5f} with dt = "
          f"{s['dt']:.4g} s against {e_ref:.5f} at dt = 1e-8 s: {100 * (e_run / e_ref - 1):+.2f} %")
PY
done
