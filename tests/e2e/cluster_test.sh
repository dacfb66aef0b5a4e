#!/usr/bin/env bash
# Shards and merge: a campaign run as K disjoint shards, each in its own database, merged into one
# gives exactly the results of a local run (bit for bit); merging is idempotent; a killed shard
# resumes; a bad source is refused before anything is merged; the Slurm script is valid shell.
# Usage: cluster_test.sh PIPEFLOW_BINARY
set -uo pipefail
bin="$1"
tmp="$(mktemp -d)"; trap 'kill $(jobs -p) 2>/dev/null; rm -rf "$tmp"' EXIT
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"

cat >"$tmp/spec.json" <<'J'
{"name": "cl", "base": {"pipe": {"length": 0.05, "aspect_ratio": 4}, "initial": {"radial_speed": 0.2},
  "time": {"duration": 0.06, "transient": 0.02, "sample_interval": 0.002}},
 "grid": {"volume_fraction": [0.15, 0.3, 0.45], "initial.seed": [1, 2]}}
J
"$bin" run "$tmp/spec.json" --db "$tmp/local.sqlite" --threads 2 >"$tmp/local.log" 2>&1 || bad "local run"
q() { "$bin" query --db "$1" --sql "$2" --format csv 2>/dev/null | tail -1; }
for i in 0 1 2; do
  "$bin" shard "$tmp/spec.json" --shards 3 --index $i --db "$tmp/shard-$i.sqlite" --threads 1 --checkpoint-every 0.1 \
    >"$tmp/s$i.log" 2>&1 &
  pid[$i]=$!
done
# Kill shard 2 part-way and resume it, as a resubmitted array task would. The kill must hit a run in
# progress (otherwise the resume below proves nothing): wait until one of shard 2's runs is running
# with a checkpoint, then SIGKILL it there, and check that the file shows it so.
running_with_checkpoint="SELECT count(*) FROM runs JOIN checkpoints USING (run_id) WHERE state = 'running'"
for _ in $(seq 1 600); do
  [ -f "$tmp/shard-2.sqlite" ] && [ "$(q "$tmp/shard-2.sqlite" "$running_with_checkpoint")" -gt 0 ] 2>/dev/null && break
  kill -0 ${pid[2]} 2>/dev/null || break
  sleep 0.05
done
kill -9 ${pid[2]} 2>/dev/null; wait ${pid[2]} 2>/dev/null; wait
n=$(q "$tmp/shard-2.sqlite" "$running_with_checkpoint")
[ "${n:-0}" -gt 0 ] && ok || bad "the kill of shard 2 did not land in a run with a checkpoint (running with checkpoints: ${n:-none}): $(tail -3 "$tmp/s2.log")"
"$bin" resume --db "$tmp/shard-2.sqlite" --threads 1 >>"$tmp/s2.log" 2>&1 || bad "shard 2 resume"
n=0; for i in 0 1 2; do
  k=$("$bin" query --db "$tmp/shard-$i.sqlite" --sql "SELECT count(*) FROM runs" --format csv | tail -1); n=$((n + k)); done
[ "$n" = 6 ] && ok || bad "shards are not a disjoint cover: $n runs"
# A bad source (missing, not a results file): exit 2 naming it, no source merged, no target made.
echo "not a database, just text long enough to look like a header page to nobody at all" >"$tmp/text.sqlite"
for src in "$tmp/missing.sqlite|no such results database" "$tmp/text.sqlite|not a database"; do
  "$bin" merge --into "$tmp/bad-target.sqlite" "$tmp/shard-0.sqlite" "${src%%|*}" >"$tmp/badmerge.log" 2>&1; rc=$?
  [ $rc -eq 2 ] && grep -q "error: sources = ${src%%|*}: .*${src#*|}" "$tmp/badmerge.log" && [ ! -e "$tmp/bad-target.sqlite" ] && ok ||
    bad "merge with a bad source ${src%%|*}: exit $rc: $(cat "$tmp/badmerge.log")"
done
"$bin" merge --into "$tmp/merged.sqlite" "$tmp"/shard-*.sqlite >"$tmp/merge.log" 2>&1 && grep -q "0 pending, 0 running, 6 done" "$tmp/merge.log" && ok || bad "merge: $(cat "$tmp/merge.log")"
# Merging the same shards again adds and changes nothing: every table's row count, and the runs'
# states and finish times, as before (from the file, not from the merge's wording).
rows_of() {
  local t
  for t in campaigns campaign_runs runs results series maps checkpoints; do printf '%s %s\n' "$t" "$(q "$1" "SELECT count(*) FROM $t")"; done
  q "$1" "SELECT group_concat(run_id || ':' || state || ':' || finished_at, ' ') FROM (SELECT * FROM runs ORDER BY run_id)"
}
rows_of "$tmp/merged.sqlite" >"$tmp/rows1.txt"
"$bin" merge --into "$tmp/merged.sqlite" "$tmp"/shard-*.sqlite >"$tmp/merge2.log" 2>&1 || bad "second merge: $(cat "$tmp/merge2.log")"
rows_of "$tmp/merged.sqlite" >"$tmp/rows2.txt"
cmp -s "$tmp/rows1.txt" "$tmp/rows2.txt" && grep -qx "runs 6" "$tmp/rows1.txt" && ! grep -qx "results 0" "$tmp/rows1.txt" && ok ||
  bad "merge not idempotent: $(paste -d'|' "$tmp/rows1.txt" "$tmp/rows2.txt" | head -8)"
same_rows "$tmp/local.sqlite" "$tmp/merged.sqlite" "merged differs from local" 6 \
  "SELECT run_id, name, value FROM results ORDER BY 1, 2" "SELECT run_id, name, hex(data) FROM series ORDER BY 1, 2" \
  "SELECT run_id, name, hex(data) FROM maps ORDER BY 1, 2"
"$bin" query --db "$tmp/merged.sqlite" --format csv | head -1 | grep -q "^run_id,initial.seed,volume_fraction,state" && ok || bad "merged campaign table"
"$bin" slurm "$tmp/spec.json" --shards 3 --partition p --dir "$tmp/slurm" --out "$tmp/job.sh" 2>/dev/null && bash -n "$tmp/job.sh" && grep -q "#SBATCH --array=0-2" "$tmp/job.sh" && grep -q "#SBATCH --open-mode=append" "$tmp/job.sh" && ok || bad "slurm script"
e2e_verdict
