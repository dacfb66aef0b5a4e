#!/usr/bin/env bash
# How well `plan` foresees a campaign's wall time: for each spec, `plan --threads T --json` (its
# estimate from a probe of the campaign's own scenes, sweep/cost_probe.hpp), then the campaign run
# for real into a fresh file with `run --threads T`, timed; prints estimate, measured and their
# ratio. A benchmark, not a test: the figures go to docs/campaigns.md ("The estimate").
# Usage: tests/bench/plan_estimate.sh [--threads T] [--bin PIPEFLOW] SPEC.json...
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
bin="$root/build/pipeflow" threads=1 specs=()
while [ $# -gt 0 ]; do
  case "$1" in
    --threads) threads="$2"; shift 2 ;;
    --bin) bin="$2"; shift 2 ;;
    -h|--help) sed -n '2,6p' "$0"; exit 0 ;;
    -*) echo "plan_estimate.sh: unknown option $1 (see --help)" >&2; exit 2 ;;
    *) specs+=("$1"); shift ;;
  esac
done
[ ${#specs[@]} -gt 0 ] || { echo "plan_estimate.sh: give at least one spec (see --help)" >&2; exit 2; }
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
echo "| campaign | runs | threads | plan's estimate [s] | measured [s] | measured / estimate |"
echo "|---|---|---|---|---|---|"
for spec in "${specs[@]}"; do
  db="$tmp/$(basename "$spec" .json).sqlite"
  est="$("$bin" plan "$spec" --db "$db" --threads "$threads" --json | /usr/bin/python3 -c 'import json,sys; d=json.load(sys.stdin); print(d["estimated_wall_seconds"], d["runs"])')"
  t0=$(date +%s.%N)
  "$bin" run "$spec" --db "$db" --threads "$threads" >"$tmp/run.log" 2>&1
  t1=$(date +%s.%N)
  read -r e n <<<"$est"
  /usr/bin/python3 -c "import sys; e, m = float(sys.argv[1]), float(sys.argv[2]) - float(sys.argv[3]); print(f'| {sys.argv[4]} | {sys.argv[5]} | {sys.argv[6]} | {e:.1f} | {m:.1f} | {m / e:.2f} |')" \
    "$e" "$t1" "$t0" "$(basename "$spec" .json)" "$n" "$threads"
done
