#!/usr/bin/env bash
# End-to-end replicates test: a tiny campaign with a replicates block runs its base grid,
# then seeds at each point until the seed-to-seed standard error of mass_flux_mean meets its target
# or max seeds ran; killed with SIGKILL again and again (until kills have landed mid-run and in the
# later seed rounds) and resumed, it ends with exactly the runs, grid values (initial.seed included) and
# results of an uninterrupted one; running the spec again adds nothing; query --aggregate gives
# one row per point; plan shows the block; a bad replicates block writes nothing.
# Usage: replicates_test.sh PIPEFLOW_BINARY
set -uo pipefail
bin="$1"
tmp="$(mktemp -d)"; trap 'kill $(jobs -p) 2>/dev/null; rm -rf "$tmp"' EXIT
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
q() { "$bin" query --db "$1" --sql "$2" --format csv | tail -n +2; }

# 0.15 meets a 0.08 % target with its two seeds; 0.3 and 0.45 do not, and stop at five.
cat >"$tmp/spec.json" <<'J'
{"name": "replicates-e2e", "base": {"pipe": {"length": 0.05, "aspect_ratio": 4},
  "initial": {"radial_speed": 0.2},
  "time": {"duration": 0.15, "transient": 0.03, "sample_interval": 0.002}},
 "grid": {"volume_fraction": [0.15, 0.3, 0.45]},
 "replicates": {"result": "mass_flux_mean", "stderr_rel": 0.0008, "min": 2, "max": 5}}
J

"$bin" plan "$tmp/spec.json" --db "$tmp/none.sqlite" >"$tmp/plan.txt" 2>&1
grep -q "replicates: 2 to 5 seeds per point" "$tmp/plan.txt" && ok || bad "plan: $(cat "$tmp/plan.txt")"
[ ! -e "$tmp/none.sqlite" ] && ok || bad "plan wrote the database"

# 1. Uninterrupted reference.
"$bin" run "$tmp/spec.json" --db "$tmp/ref.sqlite" --threads 2 >"$tmp/ref.log" 2>&1 || bad "reference run failed: $(tail -3 "$tmp/ref.log")"
n=$(q "$tmp/ref.sqlite" "SELECT count(*) FROM runs WHERE state <> 'done'")
[ "$n" = "0" ] && ok || bad "$n runs not done in the reference"
seeds=$(q "$tmp/ref.sqlite" "SELECT json_extract(grid_json, '$.\"initial.seed\"') AS s, count(*) FROM campaign_runs GROUP BY s ORDER BY s" | tr '\n' ' ')
# Every point gets seeds 1 and 2 at once; later seeds only where the target is missed.
case "$seeds" in "1,3 2,3 3,"*) ok ;; *) bad "runs per seed: '$seeds' (expected 1,3 2,3 3,...)" ;; esac
"$bin" query --db "$tmp/ref.sqlite" --aggregate --format csv \
  --columns volume_fraction,seed_runs,seeds,mass_flux_mean_seed_stderr_rel,seed_target_met >"$tmp/agg.csv"
[ "$(tail -n +2 "$tmp/agg.csv" | wc -l)" = "3" ] && ok || bad "aggregate rows: $(cat "$tmp/agg.csv")"
# A point stops at the target or at max, never before min, never beyond max.
awk -F, 'NR > 1 { if ($2 < 2 || $2 > 5 || ($5 == 0 && $2 != 5) || ($5 == 1 && $4 > 0.0008)) bad = 1 } END { exit bad }' "$tmp/agg.csv" &&
  ok || bad "seeds against target: $(cat "$tmp/agg.csv")"
grep -q ",1$" "$tmp/agg.csv" && grep -q ",5,5,.*,0$" "$tmp/agg.csv" && ok || bad "expected one point met, one at max: $(cat "$tmp/agg.csv")"
"$bin" query --db "$tmp/ref.sqlite" --format csv >"$tmp/query.csv"
head -1 "$tmp/query.csv" | grep -q "initial.seed" && ok || bad "query lacks initial.seed: $(head -1 "$tmp/query.csv")"
# The view point_results (docs/schema.md) folds the seeds as --aggregate does: per point the same
# n and the same relative standard error of mass_flux_mean (printed to 6 significant digits).
"$bin" query --db "$tmp/ref.sqlite" --aggregate --format csv \
  --columns volume_fraction,seeds,mass_flux_mean,mass_flux_mean_seed_stderr_rel |
  tail -n +2 | awk -F, '{ printf "%.6g,%d,%.6g,%.6g\n", $1, $2, $3, $4 }' | sort >"$tmp/agg-cmp.csv"
q "$tmp/ref.sqlite" "SELECT json_extract(point, '$.volume_fraction'), n, mean, stderr / abs(mean) FROM point_results
                     WHERE name = 'mass_flux_mean'" | awk -F, '{ printf "%.6g,%d,%.6g,%.6g\n", $1, $2, $3, $4 }' | sort >"$tmp/view-cmp.csv"
cmp -s "$tmp/agg-cmp.csv" "$tmp/view-cmp.csv" && [ "$(wc -l <"$tmp/view-cmp.csv")" = 3 ] && ok ||
  bad "point_results differs from --aggregate: $(paste -d' ' "$tmp/agg-cmp.csv" "$tmp/view-cmp.csv")"

# Under a sanitizer (scripts/sanitize.sh exports ASAN_OPTIONS / TSAN_OPTIONS) the runs are 5-10x
# slower and landing kills in the seed rounds took 60 of them (8 min, measured with ASan): the
# kill/resume part is left to the Release build there and the rest runs; the script then exits 77
# (ctest's SKIP_RETURN_CODE, tests/CMakeLists.txt) rather than 0, so that a pass is never reported
# for a kill/resume that did not run. Step 4 reruns the spec on a copy of the reference instead.
skipped=""
if [ -n "${ASAN_OPTIONS:-}${TSAN_OPTIONS:-}" ]; then
  skipped="kill/resume (sanitizer build; it runs with the Release binary)"
  echo "SKIPPED: $skipped"
  for f in "$tmp"/ref.sqlite*; do cp "$f" "${f/ref.sqlite/kill.sqlite}"; done
else
  # 2. Killed with SIGKILL at several moments, resumed each time: at least 8 kills, more until one
  # left a run mid-way and one landed in the seed rounds beyond min.
  kill_resume_until "$tmp/spec.json" "$tmp/kill.sqlite" "$tmp/kill.log" "json_extract(cr.grid_json, '$.\"initial.seed\"') > 2" 8
  echo "$kills kills: $midrun left a run running, $inrounds landed in the seed rounds beyond min"

  # 3. Compare: the same runs, grid values (initial.seed) and results, byte for byte.
  same_rows "$tmp/ref.sqlite" "$tmp/kill.sqlite" "differs after kill/resume" 8 \
    "SELECT run_id, grid_json FROM campaign_runs ORDER BY run_id" \
    "SELECT run_id, state, params_json FROM runs ORDER BY run_id" \
    "SELECT run_id, name, value FROM results WHERE name NOT IN ('wall_seconds', 'setup_seconds', 'particle_steps_per_second') ORDER BY run_id, name" \
    "SELECT run_id, name, hex(data) FROM series ORDER BY run_id, name"
  "$bin" query --db "$tmp/kill.sqlite" --aggregate --format csv \
    --columns volume_fraction,seed_runs,seeds,mass_flux_mean_seed_stderr_rel,seed_target_met >"$tmp/agg2.csv"
  cmp -s "$tmp/agg.csv" "$tmp/agg2.csv" && ok || bad "aggregate differs after kill/resume"
  [ "$midrun" -gt 0 ] && ok || bad "no kill left a run running"
  [ "$inrounds" -gt 0 ] && ok || bad "no kill landed in the seed rounds beyond min"
  n=$(q "$tmp/kill.sqlite" "SELECT count(*) FROM checkpoints")
  [ "$n" = "0" ] && ok || bad "orphaned checkpoints: $n"
fi

# 4. Running the finished spec again adds and repeats nothing.
before=$(q "$tmp/kill.sqlite" "SELECT count(*), max(finished_at) FROM runs")
"$bin" run "$tmp/spec.json" --db "$tmp/kill.sqlite" >"$tmp/again.log" 2>&1 || bad "rerun failed: $(cat "$tmp/again.log")"
after=$(q "$tmp/kill.sqlite" "SELECT count(*), max(finished_at) FROM runs")
[ "$before" = "$after" ] && ok || bad "rerun changed the runs: $before -> $after"

# 5. A bad replicates block: exit 2, the field named, nothing written.
sed 's/"max": 5/"max": 1/' "$tmp/spec.json" >"$tmp/bad.json"
"$bin" run "$tmp/bad.json" --db "$tmp/bad.sqlite" >"$tmp/bad.log" 2>&1; rc=$?
[ $rc -eq 2 ] && grep -q "error: replicates.max = 1: must be >= min" "$tmp/bad.log" && [ ! -e "$tmp/bad.sqlite" ] && ok ||
  bad "bad replicates block: exit $rc: $(cat "$tmp/bad.log")"
# --aggregate with --sql is refused.
"$bin" query --db "$tmp/ref.sqlite" --aggregate --sql "SELECT 1" >"$tmp/agg.log" 2>&1; rc=$?
[ $rc -eq 2 ] && grep -q "error: --aggregate" "$tmp/agg.log" && ok || bad "--aggregate --sql: exit $rc: $(cat "$tmp/agg.log")"

e2e_verdict "${skipped:+(skipped: $skipped)}" || exit 1
[ -z "$skipped" ] || exit 77
