#!/usr/bin/env bash
# Scaling benchmark (issue 5 item 4): time per step against grain count, memory per grain, and the
# 1 -> 2 thread efficiency of a campaign. A benchmark, not a test (no timing assertion anywhere).
#
# Usage: tests/bench/scaling.sh [--grains "1000 3000 10000 30000 100000"] [--sim-time T]
#          [--runs R] [--sweep-runs K] [--sweep-repeats M] [--sweep-time TS] [--no-sweep]
#          [--out DIR] [--pipeflow BIN]
#   --grains LIST   grain counts (default above). Scene: plain pipe, D/d = 5, phi = 0.2 (scene A of
#                   docs/performance.md, 3125 grains per metre), length L = N / 3125 m, so phi
#                   and the cross-section stay fixed and only the pipe length grows
#   --sim-time T    simulated seconds per run (default 0.005 = 10000 steps at dt = 5e-7 s)
#   --runs R        runs per grain count (default 3); the median time per step is used
#   --sweep-runs K  runs in the thread-efficiency campaign (default 8; equal runs, seeds 1..K,
#                   1000 grains, TS simulated seconds each)
#   --sweep-time TS simulated seconds per campaign run (default 0.05)
#   --sweep-repeats M  campaigns timed per thread count (default 3; median)
#   --no-sweep      skip the campaign part
#   --sweep-only    only the campaign part
# Law liggghts-hertz, dt = 5e-7 s, serial engine (`pipeflow simulate`), setup (placement) and
# output excluded. Two measures of the time per step:
#   wall: summary.json wall_seconds / steps (stepping only; on a loaded machine it includes the
#         time spent waiting for a core)
#   CPU:  (user + sys time of a run of T) - (that of a run of T/5), same seed, so the same
#         placement, divided by the step difference: the CPU time of the last 4/5 of the steps,
#         setup cancelled out (less sensitive to other load on the machine)
# The exponent b of t_step = a N^b is the least-squares slope of log t_step over log N (CPU).
# Memory: peak RSS of the whole process (/usr/bin/time -v "Maximum resident set size", which
# includes the initial placement), minus that of a 100-grain scene, divided by the grain
# difference: bytes per grain at each size.
# Thread efficiency: wall time of `pipeflow run SPEC --threads 1` and `--threads 2` over the same
# campaign (fresh databases), speed-up T1 / T2 (issue 5 target >= 1.9). Only meaningful on a
# quiet machine: the script prints the load average (uptime) before each part. The CPU time
# (user + sys) of both campaigns is printed too: their ratio says whether two engines at once
# cost extra work (memory bandwidth, locks), which a loaded machine cannot hide.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
grains="1000 3000 10000 30000 100000" simtime=0.005 runs=3 sweep=1 kruns=8 krep=3 ktime=0.05
sizes=1 out=/tmp/pipeflow_bench/scaling pf="$ROOT/build/pipeflow"
while (($#)); do
  case "$1" in
    --grains) grains="$2"; shift 2;;
    --sim-time) simtime="$2"; shift 2;;
    --runs) runs="$2"; shift 2;;
    --sweep-runs) kruns="$2"; shift 2;;
    --sweep-repeats) krep="$2"; shift 2;;
    --sweep-time) ktime="$2"; shift 2;;
    --no-sweep) sweep=0; shift;;
    --sweep-only) sizes=0; shift;;
    --out) out="$2"; shift 2;;
    --pipeflow) pf="$2"; shift 2;;
    -h|--help) sed -n '2,36p' "$0"; exit 0;;
    *) echo "scaling: unknown argument $1 (see --help)" >&2; exit 2;;
  esac
done
[[ -x "$pf" ]] || { echo "no pipeflow binary at $pf (cmake --build $ROOT/build -j2)" >&2; exit 1; }
[[ -x /usr/bin/time ]] || { echo "needs /usr/bin/time (Debian package time)" >&2; exit 1; }
mkdir -p "$out"
sample=$(awk -v t="$simtime" 'BEGIN{s = t / 5; if (s > 1e-3) s = 1e-3; printf "%.6g", s}')  # <= the short run
scene="$ROOT/campaigns/scenes/plain-D5-phi0.2.json"
median() { printf '%s\n' "$@" | sort -g | awk '{a[NR]=$1} END{if(NR%2) print a[(NR+1)/2]; else print (a[NR/2]+a[NR/2+1])/2}'; }
jnum() { python3 -c "import json,sys; print(json.load(open(sys.argv[1]))[sys.argv[2]])" "$1" "$2"; }
load() { uptime | sed 's/.*load average: //'; }

# One simulate of N grains for T seconds into DIR (DIR.time: /usr/bin/time -v report).
sim() {
  local n="$1" dir="$2" t="$3" len
  len=$(awk -v n="$n" 'BEGIN{printf "%.6g", n / 3125}')
  rm -rf "$dir"
  /usr/bin/time -v -o "$dir.time" "$pf" simulate "$scene" --json --out "$dir" --quiet \
    --set contact_model=liggghts-hertz --set time.dt=5e-7 --set time.duration="$t" \
    --set time.transient=0 --set pipe.length="$len" --set initial.seed=1 \
    --set time.sample_interval="$sample" > "$dir.json"
}
cpu_of() { awk -F': *' '/User time|System time/ { s += $2 } END { printf "%.4f", s }' "$1.time"; }
# One measurement of N grains: prints "wall_s_per_step cpu_s_per_step peak_rss_kB grains builds".
run_one() {
  local n="$1" dir="$2"
  sim "$n" "$dir" "$simtime"
  sim "$n" "$dir-short" "$(awk -v t="$simtime" 'BEGIN{printf "%.6g", t / 5}')"
  local w s s0 g b rss c c0
  w=$(jnum "$dir/summary.json" wall_seconds); s=$(jnum "$dir/summary.json" steps)
  s0=$(jnum "$dir-short/summary.json" steps)
  g=$(jnum "$dir/summary.json" particles); b=$(jnum "$dir/summary.json" neighbor_builds)
  rss=$(sed -n 's/.*Maximum resident set size (kbytes): *//p' "$dir.time")
  c=$(cpu_of "$dir") c0=$(cpu_of "$dir-short")
  awk -v w="$w" -v s="$s" -v s0="$s0" -v c="$c" -v c0="$c0" -v r="$rss" -v g="$g" -v b="$b" \
    'BEGIN{printf "%.6g %.6g %d %d %d\n", w / s, (c - c0) / (s - s0), r, g, b}'
}

if ((sizes)); then
load_before=$(load)
echo "load before the size sweep: $load_before" >&2
sim 100 "$out/base-100" "$simtime"
base_rss=$(sed -n 's/.*Maximum resident set size (kbytes): *//p' "$out/base-100.time")
base_g=$(jnum "$out/base-100/summary.json" particles)
rows=() xs=() ys=() yw=()
for n in $grains; do
  ts=() cs=() rs=()
  for ((k = 1; k <= runs; k++)); do
    r=$(run_one "$n" "$out/n$n-$k")
    read -r t c rss g b <<<"$r"
    ts+=("$t"); cs+=("$c"); rs+=("$rss")
    echo "N=$n run $k: wall $t s/step, CPU $c s/step, peak RSS $rss kB, $g grains, $b builds" >&2
  done
  mt=$(median "${ts[@]}") mc=$(median "${cs[@]}") mr=$(median "${rs[@]}")
  xs+=("$g") ys+=("$mc") yw+=("$mt")
  rows+=("$(awk -v n="$g" -v t="$mt" -v c="$mc" -v r="$mr" -v br="$base_rss" -v bg="$base_g" -v all="${cs[*]}" 'BEGIN{
    printf "| %d | %.4g | %.1f | %.4g | %.1f | %.3g | %d | %.0f | %s |", n, c * 1e3, c * 1e9 / n, t * 1e3, t * 1e9 / n,
      n / c, r, (r - br) * 1024 / (n - bg), all }')")
done
lsq() { paste <(printf '%s\n' "${xs[@]}") - | awk '
  { x = log($1); y = log($2); sx += x; sy += y; sxx += x * x; sxy += x * y; n++ }
  END { b = (n * sxy - sx * sy) / (n * sxx - sx * sx); a = (sy - b * sx) / n;
        printf "%.3f %.4g", b, exp(a) }'; }
read -r expo coef <<<"$(printf '%s\n' "${ys[@]}" | lsq)"
read -r expo_w _ <<<"$(printf '%s\n' "${yw[@]}" | lsq)"
load_after=$(load)

{
  echo "### Time per step and memory against grain count (median of $runs runs each)"
  echo
  echo "Machine: $(nproc) cores, $(lscpu | sed -n 's/^Model name: *//p' | head -1); pipeflow" \
       "$(git -C "$ROOT" rev-parse --short HEAD 2>/dev/null || echo '?'); plain D/d = 5, phi = 0.2, liggghts-hertz," \
       "dt = 5e-7 s, T = $simtime s per run. Load average before / after: $load_before / $load_after."
  echo
  echo "| grains | CPU ms per step | CPU ns per grain-step | wall ms per step | wall ns per grain-step | grain-steps per CPU s | peak RSS [kB] | bytes per grain (RSS - RSS(${base_g} grains)) / ΔN | all runs, CPU [s/step] |"
  echo "|---|---|---|---|---|---|---|---|---|"
  printf '%s\n' "${rows[@]}"
  echo
  echo "Least-squares fit t_step = a N^b over the sizes above (CPU): **b = $expo**, a = $coef s;" \
       "from the wall times: b = $expo_w. Peak RSS of the $base_g-grain baseline: $base_rss kB."
} | tee "$out/scaling.md"
fi

((sweep)) || exit 0

# ---- thread efficiency: one campaign of K equal runs on 1 and 2 threads
spec="$out/sweep-spec.json"
seeds=$(seq -s, 1 "$kruns")
cat > "$spec" <<JSON
{
  "name": "bench-threads",
  "description": "scaling.sh: $kruns equal runs (seeds 1..$kruns), plain D/d = 5, phi = 0.2, 1000 grains",
  "base": {"contact_model": "liggghts-hertz", "volume_fraction": 0.2,
           "pipe": {"length": 0.32, "aspect_ratio": 5},
           "time": {"dt": 5e-7, "duration": $ktime, "transient": 0, "sample_interval": 0.001}},
  "grid": {"initial.seed": [$seeds]}
}
JSON
t1=() t2=() c1=() c2=()
echo "load before the thread sweep: $(load)" >&2
sweep_load=$(load)
for ((k = 1; k <= krep; k++)); do
  for th in 1 2; do
    db="$out/threads$th-$k.sqlite"
    rm -f "$db" "$db.lock"
    t0=$(date +%s.%N)
    /usr/bin/time -f "%U %S" -o "$out/threads$th-$k.cpu" \
      "$pf" run "$spec" --db "$db" --threads "$th" > "$out/threads$th-$k.log" 2>&1
    t=$(awk -v a="$t0" -v b="$(date +%s.%N)" 'BEGIN{printf "%.3f", b - a}')
    c=$(awk '{printf "%.2f", $1 + $2}' "$out/threads$th-$k.cpu")
    echo "campaign of $kruns runs, --threads $th, repeat $k: $t s wall, $c s CPU (load $(load))" >&2
    if ((th == 1)); then t1+=("$t"); c1+=("$c"); else t2+=("$t"); c2+=("$c"); fi
  done
done
m1=$(median "${t1[@]}") m2=$(median "${t2[@]}") mc1=$(median "${c1[@]}") mc2=$(median "${c2[@]}")
{
  echo
  echo "### Campaign of $kruns equal runs (1000 grains, $ktime s each): 1 vs 2 threads (median of $krep, alternating)"
  echo
  echo "Load average before: $sweep_load."
  echo
  echo "| threads | wall time [s] (median) | CPU time user + sys [s] (median) | all runs, wall [s] | all runs, CPU [s] |"
  echo "|---|---|---|---|---|"
  echo "| 1 | $m1 | $mc1 | ${t1[*]} | ${c1[*]} |"
  echo "| 2 | $m2 | $mc2 | ${t2[*]} | ${c2[*]} |"
  echo
  awk -v a="$m1" -v b="$m2" -v x="$mc1" -v y="$mc2" 'BEGIN{printf "Speed-up T1 / T2 = **%.2f** (efficiency %.0f %%); CPU time of the 2-thread campaign / 1-thread: %.3f (1.0: running two engines at once costs no extra work). ", a / b, 50 * a / b, y / x}'
  echo "Load average after: $(load)."
} | tee -a "$out/scaling.md"
