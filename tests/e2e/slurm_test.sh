#!/usr/bin/env bash
# Under a real Slurm (docs/cluster.md "Under a real Slurm"): a one-node cluster
# (slurm_cluster.sh: munged, slurmctld and slurmd on 127.0.0.1, all in a temp folder, stopped by
# their pids at the end) runs the script `pipeflow slurm --shards 2 --out` writes, for a campaign
# with a refinement round and replicates (array tasks, the dependent merge job, the script
# submitting itself for the next rounds), while
#  - array task 0 is signalled as Slurm does before a time limit (scancel --signal=INT --batch,
#    what --signal=B:INT@120 sends), once a run of its shard is running with a checkpoint: its
#    engines checkpoint and release their runs (pending, with checkpoints), the task exits 130;
#  - array task 1 is killed (scancel --signal=KILL) once a run of its shard is running with a
#    checkpoint: that run is left running with it;
# the merge jobs submit the array again until "campaign complete", and the merged file equals a
# local run byte for byte. Then an array task whose poison run (PIPEFLOW_FAULT_CRASH_RUN) crashes
# its shard process: the task starts the shard again until the run is failed at its third death,
# the other runs finish, and the merge ends "campaign complete" with the poison run failed. Then
# MPI mode inside an allocation: sbatch -n 3 ... mpirun ... run --mpi equals the local run.
# Exit 77 (ctest: skipped) where the daemons cannot start (not root, Slurm not installed).
# The stand-in tests (cluster_rounds_test.sh) stay: they check the script's logic where no Slurm
# can start (any user, any machine), and the cases that need the queue under the test's control
# (a further merge submits nothing; runs no task runs stop with "no progress").
# Usage: slurm_test.sh PIPEFLOW_BINARY [MPIEXEC]
set -uo pipefail
export LC_ALL=C
bin="$(readlink -f "$1")"
mpiexec="${2:-}"
tmp="$(mktemp -d)"
chmod 755 "$tmp"  # slurmstepd runs the jobs as root, but the folder's files must be reachable
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
source "$(dirname "${BASH_SOURCE[0]}")/slurm_cluster.sh"
trap 'slurm_stop; kill $(jobs -p) 2>/dev/null; rm -rf "$tmp"' EXIT
q() { "$bin" query --db "$1" --sql "$2" --format csv 2>/dev/null | tail -1; }
started=$(date +%s)

slurm_start >"$tmp/why.txt"; rc=$?  # not in $( ): the daemons' pids must reach slurm_stop
if [ $rc -ne 0 ]; then echo "SKIPPED: slurm: $(cat "$tmp/why.txt")"; exit 77; fi
export SLURM_CONF="$tmp/slurm-cluster/slurm.conf"

# The campaign of cluster_rounds_test.sh: 2 x 2 base grid, one round of refinement (3 points),
# 2 or 3 seeds per point: 18 runs in 3 arrays. Longer runs, so that the signals land mid-run.
rounds_spec 0.08 >"$tmp/spec.json"
"$bin" run "$tmp/spec.json" --db "$tmp/local.sqlite" --threads 2 >"$tmp/local.log" 2>&1 || bad "local run: $(tail -3 "$tmp/local.log")"
"$bin" slurm "$tmp/spec.json" --shards 2 --cpus 1 --time 10:00 --dir "$tmp/slurm" --out "$tmp/job.sh" 2>"$tmp/slurm.log" ||
  bad "slurm script: $(cat "$tmp/slurm.log")"
# The shards checkpoint often, so that a signal finds a checkpointed run.
sed -i 's/ --threads "\$threads"/ --threads "$threads" --checkpoint-every 0.1/' "$tmp/job.sh"
out="$tmp/slurm/rounds"
job="$(sbatch --parsable "$tmp/job.sh")" || bad "sbatch: $job"

# signal_once_checkpointed SHARD TASK HOW: once a run of SHARD is running with a checkpoint, the
# shard process (its pid is the first line of its lock file) is frozen and checked again, so that
# its run cannot finish between the check and the signal (seen: the task's runs all done before
# the signal came); then the task is signalled (HOW: scancel options), and thawed once the signal
# has reached the shard (pending SIGINT) or killed it. Sets signalled to 1 if a task was signalled,
# and landed to 1 if what it left passes CHECK.
running_checkpointed="SELECT count(*) FROM runs AS r JOIN checkpoints AS c USING (run_id) WHERE r.state = 'running'"
pending_int() { local m; m="$(awk '/^ShdPnd|^SigPnd/ {print $2}' "/proc/$1/status" 2>/dev/null | tr '\n' ' ')"; for m in $m; do (( 0x$m & 2 )) && return 0; done; return 1; }
live_task() { squeue -h -t R -n pf-rounds -o "%i %K" 2>/dev/null | awk -v k="$1" '$2 == k {print $1}' | head -1; }
signal_once_checkpointed() {
  local shard="$1" index="$2" check="$3" k j pid task
  shift 3
  landed=0 signalled=0
  for ((k = 0; k < 600; k++)); do
    sleep 0.05
    [ -f "$shard" ] && [ "$(q "$shard" "$running_checkpointed")" -gt 0 ] 2>/dev/null || continue
    pid="$(head -1 "$shard.lock" 2>/dev/null)"
    [ -n "$pid" ] && kill -STOP "$pid" 2>/dev/null || continue
    task="$(live_task "$index")"  # whichever array runs this shard now
    if [ -n "$task" ] && [ "$(q "$shard" "$running_checkpointed")" -gt 0 ]; then
      scancel "$@" "$task" || { kill -CONT "$pid"; continue; }
      signalled=1
      for ((j = 0; j < 200; j++)); do kill -0 "$pid" 2>/dev/null && ! pending_int "$pid" || break; sleep 0.05; done
      kill -CONT "$pid" 2>/dev/null
      # What the task left, read as soon as its shard process is gone (before the merge job and
      # the next array, which wait for the whole array, can move it on).
      for ((j = 0; j < 200; j++)); do kill -0 "$pid" 2>/dev/null || break; sleep 0.05; done
      [ "$(q "$shard" "$check")" -gt 0 ] && landed=1
      return
    fi
    kill -CONT "$pid" 2>/dev/null
  done
}
# Both shards watched at once (one after the other, shard 1 could finish its runs, on a loaded
# machine, while shard 0 was being signalled).
# A run frozen with a checkpoint can still finish after the INT: its last sample interval, or its
# save already queued, comes before the engine looks at the stop flag (seen once in CI: "1 done,
# 0 interrupted"). That session stops all the same, so the merge job submits the shard again:
# the INT is tried on up to three of its tasks.
( for attempt in 1 2 3; do
    signal_once_checkpointed "$out/shard-0.sqlite" 0 \
      "SELECT count(*) FROM runs AS r JOIN checkpoints USING (run_id) WHERE r.state = 'pending'" --signal=INT --batch
    [ "$landed" = 1 ] || [ "$signalled" = 0 ] && break
    echo "slurm test: INT attempt $attempt: the shard's run finished before it stopped; trying the next task"
  done
  echo "$landed" >"$tmp/landed-0" ) &
watch0=$!
( signal_once_checkpointed "$out/shard-1.sqlite" 1 "$running_checkpointed" --signal=KILL
  echo "$landed" >"$tmp/landed-1" ) &
watch1=$!
wait $watch0 $watch1
interrupted_sessions() { grep -Ec ", [1-9][0-9]* interrupted" "$out/shard-0.log" 2>/dev/null; }
[ "$(cat "$tmp/landed-0" 2>/dev/null)" = 1 ] && [ "$(interrupted_sessions)" -ge 1 ] && ok ||
  bad "INT before the time limit: no run left pending with its checkpoint: $(tail -3 "$out/shard-0.log")"
[ "$(cat "$tmp/landed-1" 2>/dev/null)" = 1 ] && ok ||
  bad "KILL: no run left running with its checkpoint in shard 1: $(tail -3 "$out/shard-1.log")"

# The merge jobs go on until every run is final.
for _ in $(seq 1 900); do
  grep -q "campaign complete\|no progress" "$out/merge.log" 2>/dev/null && slurm_wait_empty 1 && break
  sleep 0.1
done
grep -q "campaign complete" "$out/merge.log" 2>/dev/null && ok || bad "merge log: $(cat "$out/merge.log" 2>&1 | tail -5)"
arrays=$(grep -c "Submitted batch job" "$out/merge.log")
echo "slurm: the merge jobs submitted $arrays more arrays; shard 0 log: $(interrupted_sessions) interrupted sessions"
[ "$arrays" -ge 3 ] && ok || bad "the merge jobs submitted $arrays arrays (the rounds and the interrupted tasks need at least 3)"
# The task logs are appended (--open-mode=append): the interrupted session is still in shard 0's
# log after the arrays that came after it.
[ "$(interrupted_sessions)" -ge 1 ] && ok || bad "shard 0's log lost its interrupted session: $(tail -3 "$out/shard-0.log")"
merged="$out/rounds.sqlite"
"$bin" status --db "$merged" --all-final >/dev/null && ok || bad "merged file not all final"
same_rows "$tmp/local.sqlite" "$merged" "slurm: merged differs from local" 15 \
  "SELECT run_id, position, grid_json FROM campaign_runs ORDER BY run_id" \
  "SELECT run_id, state, params_json FROM runs ORDER BY run_id" \
  "SELECT run_id, name, value FROM results WHERE name NOT IN ('wall_seconds', 'setup_seconds', 'particle_steps_per_second') ORDER BY 1, 2" \
  "SELECT run_id, name, hex(data) FROM series ORDER BY 1, 2" \
  "SELECT run_id, name, hex(data) FROM maps ORDER BY 1, 2"

# A poison run under Slurm: its array task's shard process dies of SIGSEGV at the run's first
# sample, again and again; the task starts the shard again each time.
cat >"$tmp/poison.json" <<'J'
{"name": "po", "base": {"pipe": {"length": 0.05, "aspect_ratio": 4}, "initial": {"radial_speed": 0.2},
  "time": {"duration": 0.06, "transient": 0.02, "sample_interval": 0.002}},
 "grid": {"volume_fraction": [0.15, 0.3], "initial.seed": [1, 2]}}
J
"$bin" run "$tmp/poison.json" --db "$tmp/po-local.sqlite" --threads 2 >/dev/null 2>&1 || bad "local poison campaign"
poison="$(q "$tmp/po-local.sqlite" "SELECT run_id FROM campaign_runs WHERE position = 1")"
"$bin" slurm "$tmp/poison.json" --shards 2 --cpus 1 --time 10:00 --dir "$tmp/slurm" --out "$tmp/po.sh" 2>/dev/null
PIPEFLOW_FAULT_CRASH_RUN="$poison" sbatch --parsable "$tmp/po.sh" >/dev/null
for _ in $(seq 1 600); do
  grep -q "campaign complete\|no progress" "$tmp/slurm/po/merge.log" 2>/dev/null && slurm_wait_empty 1 && break
  sleep 0.1
done
want="failed 3 the process died 3 times while this run was running (last: signal 11, SIGSEGV)"
pmerged="$tmp/slurm/po/po.sqlite"
grep -q "campaign complete" "$tmp/slurm/po/merge.log" 2>/dev/null &&
  [ "$(q "$pmerged" "SELECT state || ' ' || attempts || ' ' || error FROM runs WHERE run_id = '$poison'" | tr -d '"')" = "$want" ] && ok ||
  bad "slurm poison run: $(q "$pmerged" "SELECT state, error FROM runs WHERE run_id = '$poison'"): $(tail -3 "$tmp/slurm/po/merge.log" 2>&1)"
[ "$(grep -c "the shard process died (exit 139, signal 11)" "$tmp/slurm/po/shard-1.log")" = 3 ] && ok ||
  bad "slurm poison: the task did not restart its shard 3 times: $(grep -c "shard process died" "$tmp/slurm/po/shard-1.log")"
same_rows "$tmp/po-local.sqlite" "$pmerged" "slurm poison: other runs differ from local" 3 \
  "SELECT run_id, name, hex(data) FROM series WHERE run_id <> '$poison' ORDER BY 1, 2"

# MPI mode inside an allocation: rank 0 and two workers, launched by Open MPI from the job.
if [ -n "$mpiexec" ]; then
  mpi_job="$(sbatch --parsable -n 3 --output="$tmp/mpi.log" \
    --wrap "$mpiexec --allow-run-as-root -n 3 $bin run $tmp/poison.json --mpi --db $tmp/mpi.sqlite --threads 1")"
  for _ in $(seq 1 600); do [ -z "$(squeue -h -j "$mpi_job" -o %i 2>/dev/null)" ] && break; sleep 0.1; done
  same_rows "$tmp/po-local.sqlite" "$tmp/mpi.sqlite" "slurm mpi: differs from local" 4 \
    "SELECT run_id, state FROM runs ORDER BY 1" "SELECT run_id, name, hex(data) FROM series ORDER BY 1, 2"
fi

echo "slurm test: $(( $(date +%s) - started )) s"
e2e_verdict
