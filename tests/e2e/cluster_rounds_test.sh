#!/usr/bin/env bash
# Shards across rounds: a campaign with a refine and a replicates block run through the
# script `pipeflow slurm` writes, on a stand-in for Slurm, gives the runs, grid values and results
# of a local run byte for byte. Each array task runs its shard (the later rounds `shard --from` the
# merged file), the merge job merges, registers the round the merged results decide, and submits
# the script again until every run is final. Also: a merge that brought no progress does not
# submit again, and a bad `shard --from` (its own --db, missing, not a results file) is refused.
# Usage: cluster_rounds_test.sh PIPEFLOW_BINARY
set -uo pipefail
bin="$1"
tmp="$(mktemp -d)"; trap 'kill $(jobs -p) 2>/dev/null; rm -rf "$tmp"' EXIT
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"

rounds_spec 0.04 >"$tmp/spec.json"
"$bin" run "$tmp/spec.json" --db "$tmp/local.sqlite" --threads 2 >"$tmp/local.log" 2>&1 || bad "local run: $(tail -3 "$tmp/local.log")"

# The stand-in for Slurm: `sbatch` queues the job; the loop below runs the queue in order. An
# array job runs its tasks at once (SLURM_ARRAY_TASK_ID 0..K-1) and ends when all have; a
# --wrap job runs its command. --dependency=afterany on the array holds because the queue is
# run in order and a job is taken only after the one before it has ended.
mkdir -p "$tmp/fake"
cat >"$tmp/fake/sbatch" <<'S'
#!/usr/bin/env bash
printf '%q ' "$@" >>"$QUEUE"; echo >>"$QUEUE"
echo "Submitted batch job $(wc -l <"$QUEUE")"
S
chmod +x "$tmp/fake/sbatch"
export QUEUE="$tmp/queue" PATH="$tmp/fake:$PATH"
"$bin" slurm "$tmp/spec.json" --shards 2 --cpus 1 --dir "$tmp/slurm" --out "$tmp/job.sh" 2>"$tmp/slurm.log" &&
  bash -n "$tmp/job.sh" && ok || bad "slurm script: $(cat "$tmp/slurm.log")"
sbatch "$tmp/job.sh" >/dev/null
jobs_run=0 arrays=0
while [ "$jobs_run" -lt "$(wc -l <"$QUEUE")" ] && [ "$jobs_run" -lt 20 ]; do
  jobs_run=$((jobs_run + 1))
  eval "set -- $(sed -n "${jobs_run}p" "$QUEUE")"
  wrap=""
  while [ $# -gt 1 ]; do [ "$1" = --wrap ] && wrap="$2"; shift; done
  if [ -n "$wrap" ]; then
    bash -c "$wrap" >>"$tmp/slurm/rounds/merge.log" 2>&1
  else
    arrays=$((arrays + 1))
    for i in 0 1; do
      SLURM_ARRAY_TASK_ID=$i SLURM_ARRAY_JOB_ID=$jobs_run SLURM_CPUS_PER_TASK=1 bash "$1" \
        >>"$tmp/slurm/rounds/shard-$i.log" 2>&1 &
    done
    wait
  fi
done
merged="$tmp/slurm/rounds/rounds.sqlite"
# Arrays: the base grid; the refined points and the second seed of every point (seeds begin
# once the refinement has decided its last round; seeds 1..min at once); the third seeds of the
# points whose error missed the target. Then the last merge finds every run final.
[ "$arrays" = 3 ] && ok || bad "array submissions: $arrays (expected 3): $(cat "$tmp/slurm/rounds/merge.log")"
grep -q "campaign complete" "$tmp/slurm/rounds/merge.log" && ok || bad "merge log: $(cat "$tmp/slurm/rounds/merge.log")"
"$bin" status --db "$merged" --all-final >/dev/null && ok || bad "merged file not all final"
n=$("$bin" query --db "$tmp/local.sqlite" --sql "SELECT count(*) FROM runs" --format csv | tail -1)
[ "$n" -gt 14 ] && ok || bad "the local run has $n runs: no third seed, so the seed round is not tested"
same_rows "$tmp/local.sqlite" "$merged" "merged differs from local" 15 \
  "SELECT run_id, position, grid_json FROM campaign_runs ORDER BY run_id" \
  "SELECT run_id, state, params_json FROM runs ORDER BY run_id" \
  "SELECT run_id, name, value FROM results WHERE name NOT IN ('wall_seconds', 'setup_seconds', 'particle_steps_per_second') ORDER BY 1, 2" \
  "SELECT run_id, name, hex(data) FROM series ORDER BY 1, 2"
same_rows "$tmp/local.sqlite" "$merged" "merged axes differ from local" 4 "SELECT campaign, position, path FROM campaign_axes ORDER BY 1, 2"

# A further merge brings nothing and submits nothing.
lines=$(wc -l <"$QUEUE")
bash "$tmp/job.sh" merge >"$tmp/again.log" 2>&1 && grep -q "campaign complete" "$tmp/again.log" &&
  [ "$(wc -l <"$QUEUE")" = "$lines" ] && ok || bad "merge of a finished campaign: $(cat "$tmp/again.log")"
# Runs left that no task runs (here a shard file of another campaign, registered but not run):
# the merge that brings them in is progress and submits again; the next one brings nothing and
# does not.
sed 's/"name": "rounds"/"name": "other"/; s/"duration": 0.04/"duration": 0.05/' "$tmp/spec.json" >"$tmp/other.json"
"$bin" run "$tmp/other.json" --db "$tmp/slurm/rounds/shard-9.sqlite" --max-runs 0 >/dev/null 2>&1
bash "$tmp/job.sh" merge >"$tmp/left1.log" 2>&1
[ "$(wc -l <"$QUEUE")" = $((lines + 1)) ] && ok || bad "runs left: no new submission: $(cat "$tmp/left1.log")"
bash "$tmp/job.sh" merge >"$tmp/left2.log" 2>&1; rc=$?
[ $rc -eq 1 ] && grep -q "brought no progress" "$tmp/left2.log" && [ "$(wc -l <"$QUEUE")" = $((lines + 1)) ] && ok ||
  bad "no progress: exit $rc, submitted again: $(cat "$tmp/left2.log")"

# A bad --from: exit 2, the option named, nothing written.
echo "not a database, just text long enough to look like a header page to nobody at all" >"$tmp/text.sqlite"
before=$(sha256sum "$merged")
for c in "$merged|is this shard's own --db" "$tmp/missing.sqlite|no such results database" "$tmp/text.sqlite|not a database"; do
  from="${c%%|*}" want="${c#*|}"
  db="$merged"; [ "$from" = "$merged" ] || db="$tmp/new-shard.sqlite"
  [ "$from" = "$tmp/missing.sqlite" ] && db="$tmp/slurm/rounds/shard-0.sqlite"  # an existing shard file
  "$bin" shard "$tmp/spec.json" --shards 2 --index 0 --db "$db" --from "$from" >"$tmp/from.log" 2>&1; rc=$?
  [ $rc -eq 2 ] && grep -q "error: --from = $from: .*$want" "$tmp/from.log" && [ ! -e "$tmp/new-shard.sqlite" ] && ok ||
    bad "--from $from: exit $rc: $(cat "$tmp/from.log")"
done
[ "$(sha256sum "$merged")" = "$before" ] && ok || bad "a refused shard changed the merged file"
# The shards read the merged file as a snapshot (immutable: no -shm, no locks, for many hosts on
# a network file system), even after other readers (the merge job's status and query) have left
# an empty -wal and a -shm behind.
"$bin" status --db "$merged" >/dev/null
rm -f "$merged-shm"
"$bin" shard "$tmp/spec.json" --shards 2 --index 1 --db "$tmp/late.sqlite" --from "$merged" >"$tmp/late.log" 2>&1 &&
  grep -q "shard 1 of 2: 0 runs to do of the 18 decided" "$tmp/late.log" && [ ! -e "$merged-shm" ] && ok ||
  bad "shard --from read the merged file with a -shm: $(ls "$merged"* | tr '\n' ' '): $(cat "$tmp/late.log")"

e2e_verdict
