#!/usr/bin/env bash
# Side-by-side speed benchmark: pipeflow vs LIGGGHTS 3.8, both serial (one core), same scene,
# same contact law (pipeflow contact_model=liggghts-hertz), same dt = 5e-7 s, same initial state.
#
# Usage: tests/bench/throughput.sh [--scenes "A B C"] [--sim-time T] [--runs R]
#          [--brilliantov-runs RB] [--out DIR] [--pipeflow BIN] [--also LABEL=BIN ...]
#   --scenes LIST   scene letters (default "A B C"): A plain-D5-phi0.2 (3125 grains),
#                   B helix50-D5-phi0.2 (3125 grains + 522 texture spheres),
#                   C plain-D8-phi0.4 (16000 grains), D helix50-D5-phi0.4 (6250 grains +
#                   522 texture spheres, contact-dense; not in the default list)
#   --sim-time T    simulated seconds per run (default 0.05 = 100000 steps)
#   --runs R        runs of each code per scene (default 3); the median is reported
#   --brilliantov-runs RB  pipeflow runs with its default brilliantov law (default 1;
#                   0 skips them); shown for reference, LIGGGHTS has no such law
#   --out DIR       work directory (default /tmp/pipeflow_bench/throughput)
#   --pipeflow BIN  engine binary (default build/pipeflow)
#   --also LABEL=BIN  another pipeflow binary (or a wrapper script, e.g. one that sets
#                   PIPEFLOW_SIMD) run with liggghts-hertz beside the first, in the same
#                   alternation; its median and ratio to LIGGGHTS get their own columns
#                   (repeatable: a -march=native build, the previous commit's build, ...)
# Measures particle-steps/s (grains x steps / seconds; texture spheres not counted):
#   pipeflow: summary.json particle_steps_per_second (stepping only: no setup, no output;
#             the observable sampling every 1e-3 s is outside the timed stepping too)
#   LIGGGHTS: grains x steps / "Loop time" of the run (no data reading or setup; it includes
#             LIGGGHTS' own flux output every 2000 steps, which costs < 0.1 %)
# LIGGGHTS starts from the engine's initial state (initial.csv and texture.csv of the first
# pipeflow run -> tests/liggghts/make_data.py --from-csv --texture-csv), run with
# tests/liggghts/pipe.in through scripts/liggghts_compare.sh --data.
# Prints a Markdown table on stdout (progress on stderr; also saved as DIR/throughput.md).
# The first 0.05 s is mostly free fall (few contacts), so the rates are those of a dilute
# early flow; pass --sim-time for a longer run. Run it on a quiet machine: at the defaults it
# takes about 10-13 minutes on a 2-core Xeon (scene C is ~80 % of it; --scenes "A B" ~2 min).
# Debian packages: liggghts, python3-numpy, python3-scipy (installed with apt-get if missing).
set -euo pipefail
# shellcheck source=tests/bench/bench_common.sh
source "$(dirname "${BASH_SOURCE[0]}")/bench_common.sh"
ROOT="$BENCH_ROOT"

scenes="A B C" simtime=0.05 runs=3 bruns=1 out=/tmp/pipeflow_bench/throughput also=()
pf="$ROOT/build/pipeflow"
while (($#)); do
  case "$1" in
    --scenes) scenes="$2"; shift 2;;
    --sim-time) simtime="$2"; shift 2;;
    --runs) runs="$2"; shift 2;;
    --brilliantov-runs) bruns="$2"; shift 2;;
    --out) out="$2"; shift 2;;
    --pipeflow) pf="$2"; shift 2;;
    --also) also+=("$2"); shift 2;;
    -h|--help) sed -n '2,32p' "$0"; exit 0;;
    *) echo "throughput: unknown argument $1 (see --help)" >&2; exit 2;;
  esac
done
[[ -x "$pf" ]] || { echo "no pipeflow binary at $pf (cmake --build $ROOT/build -j2)" >&2; exit 1; }
((runs >= 1)) || { echo "--runs must be >= 1" >&2; exit 2; }
ensure_deps
mkdir -p "$out"

for a in "${also[@]}"; do
  [[ "$a" == *=* && -x "${a#*=}" ]] || { echo "--also $a: expected LABEL=BIN with BIN executable" >&2; exit 2; }
done

# pipeflow run: scene letter, contact model, run dir [, binary]; echoes particle_steps_per_second.
pf_run() {
  rm -rf "$3"
  "${4:-$pf}" simulate "$(scene_file "$1")" --json --out "$3" --quiet \
    --set contact_model="$2" --set time.dt="$BENCH_DT" --set time.duration="$simtime" \
    --set time.transient=0 --set initial.seed=1 > "$3.json"
  json_num "$3/summary.json" particle_steps_per_second
}

rows=() details=()
for s in $scenes; do
  sf="$(scene_file "$s")"
  pl=() lg=() br=()
  declare -A al=()  # extra binary index -> its rates (space-separated)
  pf_lh() {  # run number
    local v a
    v=$(pf_run "$s" liggghts-hertz "$out/$s-pf-lh-$1"); pl+=("$v")
    echo "$s pipeflow liggghts-hertz run $1: $v particle-steps/s" >&2
    for a in "${!also[@]}"; do
      v=$(pf_run "$s" liggghts-hertz "$out/$s-pf-also$a-$1" "${also[$a]#*=}")
      al[$a]="${al[$a]:-} $v"
      echo "$s ${also[$a]%%=*} liggghts-hertz run $1: $v particle-steps/s" >&2
    done
  }
  # The first pipeflow run writes the initial state LIGGGHTS starts from; after it the two codes
  # alternate (pipeflow, LIGGGHTS, pipeflow, ...), so a slow phase of the VM hits both alike.
  pf_lh 1
  grains=$(json_num "$out/$s-pf-lh-1/summary.json" particles)
  tex=$(json_num "$out/$s-pf-lh-1/summary.json" texture_spheres)
  steps=$(json_num "$out/$s-pf-lh-1/summary.json" steps)
  aspect=$("$PY" -c "import json,sys; print(json.load(open(sys.argv[1]))['pipe']['aspect_ratio'])" "$sf")
  data="$out/$s-liggghts.data"
  "$PY" "$ROOT/tests/liggghts/make_data.py" --aspect "$aspect" \
    --from-csv "$out/$s-pf-lh-1/initial.csv" --texture-csv "$out/$s-pf-lh-1/texture.csv" \
    --out "$data" >&2
  for ((k = 1; k <= runs; k++)); do
    line=$("$ROOT/scripts/liggghts_compare.sh" --scene "$s" --sim-time "$simtime" --data "$data" \
             --out "$out/$s-lg-$k" 2>/dev/null | grep '^liggghts scene=')
    v=$(sed -n 's/.*particle_steps_per_second=\([^ ]*\).*/\1/p' <<<"$line")
    lgrains=$(sed -n 's/.*grains=\([0-9]*\).*/\1/p' <<<"$line")
    [[ "$lgrains" == "$grains" ]] || { echo "grain count differs: $lgrains vs $grains" >&2; exit 1; }
    lg+=("$v")
    echo "$s LIGGGHTS run $k: $v particle-steps/s" >&2
    if ((k < runs)); then pf_lh $((k + 1)); fi
  done
  for ((k = 1; k <= bruns; k++)); do
    v=$(pf_run "$s" brilliantov "$out/$s-pf-br-$k"); br+=("$v")
    echo "$s pipeflow brilliantov run $k: $v particle-steps/s" >&2
  done
  mp=$(median "${pl[@]}") ml=$(median "${lg[@]}")
  mb="—"; ((bruns > 0)) && mb=$(median "${br[@]}")
  extra=""
  for a in "${!also[@]}"; do
    # shellcheck disable=SC2086
    ma=$(median ${al[$a]})
    extra+="$(awk -v p="$ma" -v l="$ml" 'BEGIN{ printf " %.3g | %.2f |", p, p/l }')"
  done
  rows+=("$(awk -v s="$s" -v g="$grains" -v t="$tex" -v st="$steps" -v p="$mp" -v l="$ml" -v b="$mb" \
    'BEGIN{ printf "| %s | %d | %d | %d | %.3g | %.3g | %.2f | %s |", s, g, t, st, p, l, p/l,
            (b == "—") ? b : sprintf("%.3g", b) }')$extra")
  g3() { (($#)) && printf '%.4g ' "$@" || printf '—'; }
  d="$s: pipeflow liggghts-hertz $(g3 "${pl[@]}"); LIGGGHTS $(g3 "${lg[@]}");"
  for a in "${!also[@]}"; do
    # shellcheck disable=SC2086
    d+=" ${also[$a]%%=*} $(g3 ${al[$a]});"
  done
  details+=("$d pipeflow brilliantov $(g3 "${br[@]}")")
done

{
  echo "### Throughput, particle-steps/s (median of $runs runs; T = $simtime s, dt = $BENCH_DT s, serial)"
  echo
  echo "Machine: $(nproc) cores (nproc), $(lscpu | sed -n 's/^Model name: *//p' | head -1);" \
       "pipeflow $(git -C "$ROOT" rev-parse --short HEAD 2>/dev/null || echo '?');" \
       "$(cd "$out" && liggghts -log none -h 2>/dev/null | sed -n 's/^LIGGGHTS (Version \(.*\), compiled.*/\1/p' | head -1)"
  echo
  head="| scene | grains | texture spheres | steps | pipeflow liggghts-hertz | LIGGGHTS 3.8 | pipeflow / LIGGGHTS | pipeflow brilliantov ($bruns run(s)) |"
  rule="|---|---|---|---|---|---|---|---|"
  for a in "${also[@]}"; do head+=" ${a%%=*} | ${a%%=*} / LIGGGHTS |"; rule+="---|---|"; done
  echo "$head"
  echo "$rule"
  printf '%s\n' "${rows[@]}"
  echo
  echo "All runs (particle-steps/s):"
  echo
  printf -- '- %s\n' "${details[@]}"
} | tee "$out/throughput.md"
