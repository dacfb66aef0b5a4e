#!/usr/bin/env bash
# Threads inside a run (docs/performance.md, "Issue 16: threads inside a run"): one run on 1 and on 2
# threads, and a campaign's tail, side by side with a previous build.
# Usage: tests/bench/threads.sh [--runs R] [--previous BIN] [--also BIN] [--only-one] [--skip-fig2] [BIN]
#   BIN             the pipeflow binary (default build/pipeflow)
#   --runs R        runs of each configuration (default 3); medians are reported
#   --previous BIN  a build without threads inside runs (e.g. of the commit before): the tail
#                   campaigns are run with it too, alternating, and the ratio printed
#   --also BIN      a build with threads inside runs (e.g. of an earlier commit): the one-run cases
#                   are also run with it on 2 threads, alternating, and the ratio printed
#   --only-one      measure 1. only
#   --skip-fig2     leave out the 42-run Fig-2 campaign (about 5 minutes per binary)
# Measures, all at dt = 5e-7 s, liggghts-hertz:
#   1. one run, 1 vs 2 threads (summary.json particle_steps_per_second, stepping only): scene C
#      (plain D/d 8, phi 0.4, 16,000 grains, 0.02 s) and a 100,000-grain pipe (D/d 20, phi 0.4,
#      L = 1 m, 0.003 s), and a 36,000-grain helix pipe (scene D at D/d 12, 0.06 s) at dt auto,
#      where the list is rebuilt every ~200 steps and the neighbour build weighs more; the
#      results' bits compared;
#   2. the size threshold: plain D/d 5, phi 0.2 pipes of 390-3,125 grains (L = 0.125-1 m), 1 vs 2
#      threads with PIPEFLOW_THREAD_MIN_GRAINS=0;
#   3. the tail: a campaign of 3 equal runs (scene C, 0.03 s) on 2 threads, wall time;
#   4. the Fig-2 campaign (campaigns/paper/fig2-mono-plain.json, 42 runs) on 2 threads, wall time.
# The machine should be otherwise idle (2 cores: every thread counts).
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/bench_common.sh"
runs=3 prev="" also="" only_one=0 fig2=1 bin="$BENCH_ROOT/build/pipeflow" out=/tmp/pipeflow_bench/threads
while [ $# -gt 0 ]; do
  case "$1" in
    --runs) runs="$2"; shift 2;;
    --previous) prev="$2"; shift 2;;
    --also) also="$2"; shift 2;;
    --only-one) only_one=1; shift;;
    --skip-fig2) fig2=0; shift;;
    -h|--help) sed -n 2,23p "$0"; exit 0;;
    -*) echo "unknown option $1 (see --help)" >&2; exit 2;;
    *) bin="$1"; shift;;
  esac
done
[ -x "$bin" ] || { echo "no pipeflow binary at $bin" >&2; exit 2; }
[ -z "$prev" ] || [ -x "$prev" ] || { echo "--previous $prev: not executable" >&2; exit 2; }
[ -z "$also" ] || [ -x "$also" ] || { echo "--also $also: not executable" >&2; exit 2; }
PY=/usr/bin/python3
mkdir -p "$out"
echo "machine: $(lscpu | sed -n 's/^Model name: *//p'), $(nproc) cores; $(date -u +%F)"

# One run: scene file, threads, out dir, extra --set arguments...; echoes particle-steps/s.
# ONE_BIN overrides the binary.
one() {
  local sf="$1" t="$2" d="$3"; shift 3
  rm -rf "$d"
  "${ONE_BIN:-$bin}" simulate "$sf" --quiet --threads "$t" --out "$d" --set contact_model=liggghts-hertz \
    --set time.dt="$BENCH_DT" --set time.transient=0 --set initial.seed=1 "$@" >/dev/null
  json_num "$d/summary.json" particle_steps_per_second
}
same_files() {  # the two run folders' files byte for byte (summary.json holds the wall time)
  local f
  for f in "$1"/*.csv; do cmp -s "$f" "$2/$(basename "$f")" || { echo "DIFFER: $(basename "$f")"; return; }; done
  echo "identical"
}

echo "== 1. one run on 1 and 2 threads (median of $runs, alternating)"
C="$(scene_file C)"
for case in "C|$C|--set time.duration=0.02" \
            "100k|$C|--set pipe.aspect_ratio=20 --set time.duration=0.003 --set time.sample_interval=0.001" \
            "helix-auto|$(scene_file D)|--set pipe.aspect_ratio=12 --set time.duration=0.06 --set time.sample_interval=0.02 --set time.dt=auto"; do
  IFS='|' read -r label sf sets <<<"$case"
  r1=() r2=() ra=()
  for ((k = 1; k <= runs; k++)); do
    # shellcheck disable=SC2086
    r1+=("$(one "$sf" 1 "$out/$label-t1" $sets)")
    # shellcheck disable=SC2086
    r2+=("$(one "$sf" 2 "$out/$label-t2" $sets)")
    # shellcheck disable=SC2086
    [ -z "$also" ] || ra+=("$(ONE_BIN="$also" one "$sf" 2 "$out/$label-a2" $sets)")
  done
  m1=$(median "${r1[@]}") m2=$(median "${r2[@]}")
  printf '%s: %s grains, 1 thread %.4g, 2 threads %.4g particle-steps/s, speed-up %.3f; files %s\n' \
    "$label" "$(json_num "$out/$label-t1/summary.json" particles)" "$m1" "$m2" \
    "$("$PY" -c "print($m2/$m1)")" "$(same_files "$out/$label-t1" "$out/$label-t2")"
  echo "  runs: 1 thread ${r1[*]}; 2 threads ${r2[*]}; builds $(json_num "$out/$label-t1/summary.json" neighbor_builds)"
  if [ -n "$also" ]; then
    ma=$(median "${ra[@]}")
    printf '  --also build on 2 threads: %.4g particle-steps/s; this build / it %.3f; files %s (runs: %s)\n' \
      "$ma" "$("$PY" -c "print($m2/$ma)")" "$(same_files "$out/$label-t2" "$out/$label-a2")" "${ra[*]}"
  fi
done
[ "$only_one" = 0 ] || exit 0

echo "== 2. size threshold (PIPEFLOW_THREAD_MIN_GRAINS=0, median of $runs)"
A="$(scene_file A)"
for L in 0.125 0.25 0.5 1; do
  r1=() r2=()
  for ((k = 1; k <= runs; k++)); do
    r1+=("$(one "$A" 1 "$out/A$L-t1" --set pipe.length=$L --set time.duration=0.02)")
    r2+=("$(PIPEFLOW_THREAD_MIN_GRAINS=0 one "$A" 2 "$out/A$L-t2" --set pipe.length=$L --set time.duration=0.02)")
  done
  m1=$(median "${r1[@]}") m2=$(median "${r2[@]}")
  printf 'L = %s m: %s grains, 1 thread %.4g, 2 threads %.4g, speed-up %.3f\n' "$L" \
    "$(json_num "$out/A$L-t1/summary.json" particles)" "$m1" "$m2" "$("$PY" -c "print($m2/$m1)")"
done

# A campaign run with binary $1 into a fresh database; echoes the wall seconds.
campaign() {
  local b="$1" spec="$2" db="$3" s
  rm -f "$db" "$db".*
  s=$(date +%s.%N)
  "$b" run "$spec" --db "$db" --threads 2 >/dev/null 2>&1
  "$PY" -c "import sys; print(round(float(sys.argv[2]) - float(sys.argv[1]), 2))" "$s" "$(date +%s.%N)"
}

echo "== 3. the tail: 3 equal runs on 2 threads (median of $runs)"
cat >"$out/tail.json" <<J
{"name": "tail3", "base": $(cat "$C"),
 "grid": {"initial.seed": [1, 2, 3]}}
J
"$PY" - "$out/tail.json" <<'P'
import json, sys
p = sys.argv[1]; s = json.load(open(p))
s["base"].update({"contact_model": "liggghts-hertz"})
s["base"]["time"].update({"dt": 5e-7, "duration": 0.03, "transient": 0.01})
json.dump(s, open(p, "w"))
P
tn=() tp=()
for ((k = 1; k <= runs; k++)); do
  tn+=("$(campaign "$bin" "$out/tail.json" "$out/tail-new.sqlite")")
  [ -z "$prev" ] || tp+=("$(campaign "$prev" "$out/tail.json" "$out/tail-prev.sqlite")")
done
if [ -n "$prev" ]; then
  printf 'tail: %s s, previous build %s s, ratio %.3f (runs: %s | %s)\n' "$(median "${tn[@]}")" "$(median "${tp[@]}")" \
    "$("$PY" -c "print($(median "${tp[@]}")/$(median "${tn[@]}"))")" "${tn[*]}" "${tp[*]}"
  a=$("$bin" query --db "$out/tail-new.sqlite" --format csv --columns mass_flux_mean,mass_flux_final | md5sum)
  b=$("$prev" query --db "$out/tail-prev.sqlite" --format csv --columns mass_flux_mean,mass_flux_final | md5sum)
  [ "$a" = "$b" ] && echo "tail: results identical to the previous build's" || echo "tail: results DIFFER from the previous build's"
else
  printf 'tail: %s s (runs: %s)\n' "$(median "${tn[@]}")" "${tn[*]}"
fi

if [ "$fig2" = 1 ]; then
  echo "== 4. Fig-2 campaign (42 runs) on 2 threads, once per binary"
  f2="$BENCH_ROOT/campaigns/paper/fig2-mono-plain.json"
  printf 'fig2: %s s\n' "$(campaign "$bin" "$f2" "$out/fig2-new.sqlite")"
  [ -z "$prev" ] || printf 'fig2, previous build: %s s\n' "$(campaign "$prev" "$f2" "$out/fig2-prev.sqlite")"
fi
