#!/usr/bin/env bash
# End-to-end refinement test: a tiny campaign with a refine block runs its base grid and
# its rounds of refinement; killed with SIGKILL at several moments (in the base grid and in the
# rounds) and resumed, it ends with exactly the runs, grid values (refine_round included) and
# results of an uninterrupted one; running the spec again adds and repeats nothing; plan shows
# the bound on refined runs; status shows the rounds; a bad refine block writes nothing.
# Usage: refine_test.sh PIPEFLOW_BINARY
set -uo pipefail
bin="$1"
tmp="$(mktemp -d)"; trap 'kill $(jobs -p) 2>/dev/null; rm -rf "$tmp"' EXIT
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
q() { "$bin" query --db "$1" --sql "$2" --format csv | tail -n +2; }

# 0.15 s runs: the campaign lasts about 5 s on 2 threads, so the kills (after 1.2-3.5 s) land in
# its base grid and in its rounds (with 0.06 s runs it lasted 2 s, and a session could finish
# before any kill had left a run running).
cat >"$tmp/spec.json" <<'J'
{"name": "refine-e2e", "base": {"pipe": {"length": 0.05},
  "initial": {"radial_speed": 0.2},
  "time": {"duration": 0.15, "transient": 0.05, "sample_interval": 0.002}},
 "grid": {"volume_fraction": [0.15, 0.45], "pipe.aspect_ratio": [4, 6]},
 "refine": {"axes": ["volume_fraction", "pipe.aspect_ratio"], "by": "mass_flux_mean",
            "rounds": 2, "max_runs": 8}}
J

# plan: the base grid and the bound on refined runs.
"$bin" plan "$tmp/spec.json" --db "$tmp/none.sqlite" >"$tmp/plan.txt" 2>&1
grep -q "4 runs in the base grid" "$tmp/plan.txt" && grep -q "refine: up to 8 more runs in 2 rounds" "$tmp/plan.txt" && ok ||
  bad "plan: $(cat "$tmp/plan.txt")"
[ ! -e "$tmp/none.sqlite" ] && ok || bad "plan wrote the database"

# 1. Uninterrupted reference.
"$bin" run "$tmp/spec.json" --db "$tmp/ref.sqlite" --threads 2 >"$tmp/ref.log" 2>&1 || bad "reference run failed: $(tail -3 "$tmp/ref.log")"
rounds=$(q "$tmp/ref.sqlite" "SELECT json_extract(grid_json, '$.refine_round') AS k, count(*) FROM campaign_runs GROUP BY k ORDER BY k" | tr '\n' ' ')
# The one base cell's corners differ in flux by the whole range: round 1 splits it (5 points);
# round 2 spends the 3 left of max_runs.
[ "$rounds" = "0,4 1,5 2,3 " ] && ok || bad "runs per round: '$rounds' (expected 0,4 1,5 2,3)"
n=$(q "$tmp/ref.sqlite" "SELECT count(*) FROM runs WHERE state <> 'done'")
[ "$n" = "0" ] && ok || bad "$n runs not done in the reference"
# Round 1's points are the midpoints of the base cell: its centre and four edge midpoints.
mids=$(q "$tmp/ref.sqlite" "SELECT json_extract(grid_json, '$.volume_fraction') || ' ' || json_extract(grid_json, '$.\"pipe.aspect_ratio\"') FROM campaign_runs WHERE json_extract(grid_json, '$.refine_round') = 1 ORDER BY 1" | tr '\n' ',')
[ "$mids" = "0.15 5.0,0.3 4.0,0.3 5.0,0.3 6.0,0.45 5.0," ] && ok || bad "round 1 points: $mids"
# query shows refine_round as a column; status shows the rounds.
"$bin" query --db "$tmp/ref.sqlite" --format csv >"$tmp/query.csv"
head -1 "$tmp/query.csv" | grep -q "refine_round" && ok || bad "query lacks refine_round: $(head -1 "$tmp/query.csv")"
"$bin" status --db "$tmp/ref.sqlite" >"$tmp/status.txt"
grep -q "refine_round 2: 3 runs, 3 done" "$tmp/status.txt" && ok || bad "status: $(cat "$tmp/status.txt")"

# plot phase takes the irregular point set (refine_round is not a parameter to fix with --where).
"$bin" plot phase --db "$tmp/ref.sqlite" --x volume_fraction --y pipe.aspect_ratio --metric mass_flux_mean \
  --out "$tmp/phase.svg" >"$tmp/plot.log" 2>&1 && grep -q "12 runs" "$tmp/plot.log" && [ -s "$tmp/phase.svg" ] && ok ||
  bad "plot phase on a refined campaign: $(cat "$tmp/plot.log")"

# 2. Killed with SIGKILL at several moments (base grid and rounds), resumed each time: at least 7
# kills, more until one left a run `running` (mid-run) and one left refined runs registered but not
# all done (inside the rounds). Both must happen, or the test proves little.
kill_resume_until "$tmp/spec.json" "$tmp/kill.sqlite" "$tmp/kill.log" "json_extract(cr.grid_json, '$.refine_round') > 0" 7
echo "$kills kills: $midrun left a run running, $inrounds landed inside the rounds of refinement"

# 3. Compare: the same runs, grid values (with refine_round) and results, byte for byte.
same_rows "$tmp/ref.sqlite" "$tmp/kill.sqlite" "differs after kill/resume" 12 \
  "SELECT run_id, grid_json FROM campaign_runs ORDER BY run_id" \
  "SELECT run_id, state, params_json FROM runs ORDER BY run_id" \
  "SELECT run_id, name, value FROM results WHERE name NOT IN ('wall_seconds', 'setup_seconds', 'particle_steps_per_second') ORDER BY run_id, name" \
  "SELECT run_id, name, hex(data) FROM series ORDER BY run_id, name" \
  "SELECT run_id, name, hex(data) FROM maps ORDER BY run_id, name"
[ "$midrun" -gt 0 ] && ok || bad "no kill left a run running"
[ "$inrounds" -gt 0 ] && ok || bad "no kill landed inside the rounds of refinement"
n=$(q "$tmp/kill.sqlite" "SELECT count(*) FROM checkpoints")
[ "$n" = "0" ] && ok || bad "orphaned checkpoints: $n"

# 4. Running the finished spec again adds and repeats nothing.
before=$(q "$tmp/kill.sqlite" "SELECT count(*), max(finished_at) FROM runs")
"$bin" run "$tmp/spec.json" --db "$tmp/kill.sqlite" >"$tmp/again.log" 2>&1 || bad "rerun failed: $(cat "$tmp/again.log")"
after=$(q "$tmp/kill.sqlite" "SELECT count(*), max(finished_at) FROM runs")
[ "$before" = "$after" ] && ok || bad "rerun changed the runs: $before -> $after"

# 5. A bad refine block: exit 2, the field named, nothing written.
sed 's/"rounds": 2/"rounds": 0/' "$tmp/spec.json" >"$tmp/bad.json"
"$bin" run "$tmp/bad.json" --db "$tmp/bad.sqlite" >"$tmp/bad.log" 2>&1; rc=$?
[ $rc -eq 2 ] && grep -q "error: refine.rounds = 0: must lie in" "$tmp/bad.log" && [ ! -e "$tmp/bad.sqlite" ] && ok ||
  bad "bad refine block: exit $rc: $(cat "$tmp/bad.log")"

e2e_verdict
