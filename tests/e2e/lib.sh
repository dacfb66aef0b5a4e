# Shared by the end-to-end scripts, sourced right after they set bin and tmp.

# The tally: ok counts a check that held, bad counts one that did not and prints why;
# e2e_verdict prints the counts (and any words given) and is the script's exit status.
pass=0; fail=0
ok()  { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL: $*"; }
e2e_verdict() { echo "$pass passed, $fail failed${1:+ $1}"; [ "$fail" -eq 0 ]; }

# same_rows REF_DB DB LABEL MIN_ROWS SQL...: each query gives the same bytes from both files and at
# least MIN_ROWS rows (a comparison of two empty answers proves nothing).
same_rows() {
  local ref="$1" db="$2" label="$3" min="$4" sql
  shift 4
  for sql in "$@"; do
    "$bin" query --db "$ref" --sql "$sql" --format csv | tail -n +2 >"$tmp/same_a.csv"
    "$bin" query --db "$db" --sql "$sql" --format csv | tail -n +2 >"$tmp/same_b.csv"
    if cmp -s "$tmp/same_a.csv" "$tmp/same_b.csv" && [ "$(wc -l <"$tmp/same_a.csv")" -ge "$min" ]; then ok
    else bad "$label: ${sql:0:50}"; fi
  done
}

# kill_resume_until SPEC DB LOG ROUND_WHERE MIN_KILLS: `run SPEC` into DB, SIGKILLed after 1 s, then
# `resume` killed after varying delays, at least MIN_KILLS kills in all and more (up to 100) until
# one kill has left a run `running` (midrun) and one has left a run of a later round unfinished
# (inrounds: a run of campaign_runs AS cr matching ROUND_WHERE not done), so that a slower binary
# is killed in the same phases; stops when a session finishes before its kill. Then one last
# resume. Sets kills, midrun and inrounds; logs to LOG.
kill_resume_until() {
  local spec="$1" db="$2" log="$3" where="$4" min="$5" pid k
  local delays=(1.5 2.5 1.2 3.0 2.0 3.5 2.5 1.8 2.2 1.6 2.8 1.4 2.6 1.9 3.2 1.3 2.4 1.7 2.9 2.1)
  count() { "$bin" query --db "$db" --sql "$1" --format csv | tail -n +2; }
  after_kill() {
    [ "$(count "SELECT count(*) FROM runs WHERE state = 'running'")" -gt 0 ] && midrun=$((midrun + 1))
    [ "$(count "SELECT count(*) FROM campaign_runs AS cr JOIN runs AS r USING (run_id) WHERE r.state <> 'done' AND $where")" -gt 0 ] &&
      inrounds=$((inrounds + 1))
  }
  "$bin" run "$spec" --db "$db" --threads 2 --checkpoint-every 0.2 >"$log" 2>&1 &
  pid=$!; sleep 1.0; kill -9 $pid 2>/dev/null; wait $pid 2>/dev/null
  kills=1 midrun=0 inrounds=0
  after_kill
  for ((k = 0; k < 100; k++)); do
    [ $kills -ge "$min" ] && [ $midrun -gt 0 ] && [ $inrounds -gt 0 ] && break
    "$bin" resume --db "$db" --threads 2 --checkpoint-every 0.2 >>"$log" 2>&1 &
    pid=$!; sleep "${delays[$((k % ${#delays[@]}))]}"
    if ! kill -0 $pid 2>/dev/null; then wait $pid 2>/dev/null; break; fi  # finished before the kill
    kill -9 $pid 2>/dev/null; wait $pid 2>/dev/null
    kills=$((kills + 1))
    after_kill
  done
  "$bin" resume --db "$db" --threads 2 --checkpoint-every 0.2 >>"$log" 2>&1 || bad "final resume failed: $(tail -3 "$log")"
}

# rounds_spec DURATION: the campaign of the tests of shards across rounds (cluster_rounds_test.sh,
# slurm_test.sh) with runs of DURATION simulated seconds: a 2 x 2 base grid, one round of
# refinement (3 more points), then 2 or 3 seeds per point: the third seed depends on the first
# two's results, so the seeds are a round of their own.
rounds_spec() {
  cat <<J
{"name": "rounds", "base": {"pipe": {"length": 0.05}, "initial": {"radial_speed": 0.2},
  "time": {"duration": $1, "transient": 0.01, "sample_interval": 0.002}},
 "grid": {"volume_fraction": [0.15, 0.45], "pipe.aspect_ratio": [4, 6]},
 "refine": {"axes": ["volume_fraction", "pipe.aspect_ratio"], "by": "mass_flux_mean", "rounds": 1, "max_runs": 3},
 "replicates": {"result": "mass_flux_mean", "stderr_rel": 0.002, "min": 2, "max": 3}}
J
}
