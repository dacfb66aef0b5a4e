#!/usr/bin/env bash
# How well `plan` foresees a campaign's wall time: for each spec, `plan --threads T --json` (its
# estimate from a probe of the campaign's own scenes, sweep/cost_probe.hpp), then the campaign run
# for real into a fresh file with `run --threads T`, timed; prints estimate, measured and their
# ratio. The probe times in processor seconds (the estimate is that of cores the campaign has to
# itself), so the run's processor seconds (user + system) are printed beside its wall time: on a
# quiet machine the two agree; on a shared one the processor time is the fair comparison.
# A benchmark, not a test: the figures go to docs/campaigns.md ("The estimate").
# Usage: tests/bench/plan_estimate.sh [--threads T] [--bin PIPEFLOW] SPEC.json...
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
bin="$root/build/pipeflow" threads=1 specs=()
while [ $# -gt 0 ]; do
  case "$1" in
    --threads) threads="$2"; shift 2 ;;
    --bin) bin="$2"; shift 2 ;;
    -h|--help) sed -n '2,9p' "$0"; exit 0 ;;
    -*) echo "plan_estimate.sh: unknown option $1 (see --help)" >&2; exit 2 ;;
    *) specs+=("$1"); shift ;;
  esac
done
[ ${#specs[@]} -gt 0 ] || { echo "plan_estimate.sh: give at least one spec (see --help)" >&2; exit 2; }
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
echo "| campaign | runs | threads | plan's estimate [s] | measured wall [s] | measured processor [s] / threads | wall / estimate | processor / estimate |"
echo "|---|---|---|---|---|---|---|---|"
for spec in "${specs[@]}"; do
  db="$tmp/$(basename "$spec" .json).sqlite"
  est="$("$bin" plan "$spec" --db "$db" --threads "$threads" --json | /usr/bin/python3 -c 'import json,sys; d=json.load(sys.stdin); print(d["estimated_wall_seconds"], d["runs"])')"
  read -r e n <<<"$est"
  # The run as a child of Python, for its wall time and its processor time (resource.getrusage).
  /usr/bin/python3 - "$e" "$(basename "$spec" .json)" "$n" "$threads" "$bin" "$spec" "$db" "$tmp/run.log" <<'PY'
import resource, subprocess, sys, time
e, name, n, threads, b, spec, db, log = sys.argv[1:]
e = float(e)
t0 = time.monotonic()
with open(log, "w") as out:
    subprocess.run([b, "run", spec, "--db", db, "--threads", threads], stdout=out, stderr=subprocess.STDOUT, check=True)
wall = time.monotonic() - t0
ru = resource.getrusage(resource.RUSAGE_CHILDREN)
cpu = (ru.ru_utime + ru.ru_stime) / int(threads)
print(f"| {name} | {n} | {threads} | {e:.1f} | {wall:.1f} | {cpu:.1f} | {wall / e:.2f} | {cpu / e:.2f} |")
PY
done
