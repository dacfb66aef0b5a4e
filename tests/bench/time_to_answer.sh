#!/usr/bin/env bash
# Time to answer (issue 5 item 3): the steady 50 mm-helix run (scene B: D/d = 5, phi = 0.2,
# L = 1 m) for T = 0.3 s simulated, pipeflow with its defaults (brilliantov, "dt": "auto")
# against LIGGGHTS 3.8 at the paper's dt = 5e-7 s, both serial, from the same initial state.
#
# Usage: tests/bench/time_to_answer.sh [--runs R] [--sim-time T] [--out DIR] [--pipeflow BIN]
#          [--law brilliantov|liggghts-hertz]
#   --law  pipeflow's contact law (default brilliantov, the paper's; liggghts-hertz is LIGGGHTS'
#          own law, so the answer to match is LIGGGHTS' flux). Both codes' mean flux over
#          [0.1 s, T] is printed beside the times (each code is deterministic from the shared
#          initial state, so one number each).
# Times (median of R runs, default 3):
#   pipeflow: the whole `pipeflow simulate` process (setup, initial packing, stepping, output)
#             and its stepping alone (summary.json wall_seconds)
#   LIGGGHTS: its "Loop time" (stepping only; reading the data file and setup excluded)
# The ratio LIGGGHTS loop / pipeflow whole process is the conservative speed-up. After the first
# pipeflow run (it writes the initial state LIGGGHTS starts from) the two codes alternate, so a
# slow phase of the VM slows both.
# The flux accuracy of "auto" is measured separately over 8 seeds (tests/bench/dt/, see
# docs/performance.md "Time step against error"): a single chaotic run cannot resolve 1 %.
# Debian packages: liggghts, python3-numpy, python3-scipy (installed with apt-get if missing).
set -euo pipefail
# shellcheck source=tests/bench/bench_common.sh
source "$(dirname "${BASH_SOURCE[0]}")/bench_common.sh"
ROOT="$BENCH_ROOT"
runs=3 simtime=0.3 out=/tmp/pipeflow_bench/time_to_answer pf="$ROOT/build/pipeflow" law=brilliantov
while (($#)); do
  case "$1" in
    --runs) runs="$2"; shift 2;;
    --sim-time) simtime="$2"; shift 2;;
    --out) out="$2"; shift 2;;
    --pipeflow) pf="$2"; shift 2;;
    --law) law="$2"; shift 2;;
    -h|--help) sed -n '2,21p' "$0"; exit 0;;
    *) echo "time_to_answer: unknown argument $1 (see --help)" >&2; exit 2;;
  esac
done
[[ -x "$pf" ]] || { echo "no pipeflow binary at $pf" >&2; exit 1; }
[[ "$law" == brilliantov || "$law" == liggghts-hertz ]] ||
  { echo "time_to_answer: --law $law: expected brilliantov or liggghts-hertz" >&2; exit 2; }
ensure_deps
mkdir -p "$out"
sf="$(scene_file B)"
whole=() stepping=() lg=()
pf_run() {  # run number
  rm -rf "$out/pf-$1"
  local t0 t1
  t0=$(date +%s.%N)
  "$pf" simulate "$sf" --json --out "$out/pf-$1" --quiet --set time.dt=auto --set contact_model="$law" \
    --set time.duration="$simtime" --set time.transient=0.1 > "$out/pf-$1.json"
  t1=$(date +%s.%N)
  whole+=("$(awk -v a="$t0" -v b="$t1" 'BEGIN{print b - a}')")
  stepping+=("$(json_num "$out/pf-$1/summary.json" wall_seconds)")
  echo "pipeflow run $1: whole ${whole[-1]} s, stepping ${stepping[-1]} s" >&2
}
lg_run() {  # run number
  local line
  line=$("$ROOT/scripts/liggghts_compare.sh" --scene B --sim-time "$simtime" --data "$data" \
           --out "$out/lg-$1" 2>/dev/null | grep '^liggghts scene=')
  lg+=("$(sed -n 's/.*loop_seconds=\([^ ]*\).*/\1/p' <<<"$line")")
  echo "LIGGGHTS run $1: loop ${lg[-1]} s" >&2
}
# The first pipeflow run writes the initial state LIGGGHTS starts from; after it the two codes
# alternate (pipeflow, LIGGGHTS, pipeflow, ...), so a slow phase of the VM hits both alike.
pf_run 1
dt=$(json_num "$out/pf-1/summary.json" dt)
data="$out/liggghts.data"
"$PY" "$ROOT/tests/liggghts/make_data.py" --aspect 5 --from-csv "$out/pf-1/initial.csv" \
  --texture-csv "$out/pf-1/texture.csv" --out "$data" >&2
for ((k = 1; k <= runs; k++)); do
  lg_run "$k"
  if ((k < runs)); then pf_run $((k + 1)); fi
done
mw=$(median "${whole[@]}") ms=$(median "${stepping[@]}") ml=$(median "${lg[@]}")
qp=$(json_num "$out/pf-1/summary.json" mass_flux_mean)
qp_err=$(json_num "$out/pf-1/summary.json" mass_flux_stderr)
ql=$(awk '$1 !~ /^#/ && $1 >= 0.1 - 1e-9 { s += $2; n++ } END { printf "%.6g", s / n }' "$out/lg-1/flux_B.txt")
{
  echo "### Time to answer: scene B, $law, T = $simtime s (median of $runs runs, serial)"
  echo
  echo "Machine: $(nproc) cores, $(lscpu | sed -n 's/^Model name: *//p' | head -1); load: $(cut -d' ' -f1-3 /proc/loadavg);" \
       "pipeflow $(git -C "$ROOT" rev-parse --short HEAD 2>/dev/null || echo '?')"
  echo
  echo "| code | dt [s] | time [s] | LIGGGHTS / this |"
  echo "|---|---|---|---|"
  awk -v d="$dt" -v w="$mw" -v s="$ms" -v l="$ml" -v law="$law" 'BEGIN{
    printf "| pipeflow %s, dt auto, whole process | %.4g | %.3g | %.1fx |\n", law, d, w, l / w
    printf "| pipeflow %s, dt auto, stepping only | %.4g | %.3g | %.1fx |\n", law, d, s, l / s
    printf "| LIGGGHTS 3.8 hertz, loop time | 5e-07 | %.3g | 1 |\n", l }'
  echo
  echo "All runs: pipeflow whole ${whole[*]} s; stepping ${stepping[*]} s; LIGGGHTS loop ${lg[*]} s"
  echo
  awk -v p="$qp" -v e="$qp_err" -v l="$ql" 'BEGIN{ printf "Mean flux over [0.1 s, T]: pipeflow %.4g ± %.2g kg/s (batch means), LIGGGHTS %.4g kg/s: pipeflow/LIGGGHTS - 1 = %+.2f %%\n", p, e, l, 100 * (p / l - 1) }'
} | tee "$out/time_to_answer.md"
