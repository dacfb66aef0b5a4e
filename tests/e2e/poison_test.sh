#!/usr/bin/env bash
# Poison runs (docs/faults.md "Poison runs"): a run that kills its own process
# (PIPEFLOW_FAULT_CRASH_RUN, the tests' fault hook) is failed for good at its third death in a
# row with "the process died 3 times while this run was running (last: signal ...)", within 3
# resumes, while every other run finishes with the bytes of a local run; `status` lists it;
# `resume --retry-failed` runs it again. Locally with SIGSEGV (recorded by the crash handler, so
# only the crashing run is blamed, on 2 threads) and SIGKILL (nothing records it: the run that
# made no progress is blamed), and under MPI, where a worker rank dies and mpirun ends the job.
# The Slurm case (an array task dies) is in slurm_test.sh.
# Usage: poison_test.sh PIPEFLOW_BINARY [MPIEXEC]
set -uo pipefail
export LC_ALL=C
# Under ASan the sanitizer catches SIGSEGV itself and aborts (SIGABRT, exit 134) before the crash
# handler sees it; these tests are about that handler, so the sanitizer leaves SIGSEGV to it
# (ignored by a binary built without ASan).
export ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}handle_segv=0"
bin="$1"
mpiexec="${2:-}"
tmp="$(mktemp -d)"; trap 'kill $(jobs -p) 2>/dev/null; rm -rf "$tmp"' EXIT
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
q() { "$bin" query --db "$1" --sql "$2" --format csv | tail -1; }

cat >"$tmp/spec.json" <<'J'
{"name": "po", "base": {"pipe": {"length": 0.05, "aspect_ratio": 4}, "initial": {"radial_speed": 0.2},
  "time": {"duration": 0.06, "transient": 0.02, "sample_interval": 0.002}},
 "grid": {"volume_fraction": [0.15, 0.3], "initial.seed": [1, 2]}}
J
"$bin" run "$tmp/spec.json" --db "$tmp/local.sqlite" --threads 2 >"$tmp/local.log" 2>&1 || bad "local run: $(tail -3 "$tmp/local.log")"
# The poison run: the second of the campaign, so that the first is in flight beside it on 2 threads.
poison="$(q "$tmp/local.sqlite" "SELECT run_id FROM campaign_runs WHERE position = 1")"
others="run_id <> '$poison'"

# poisoned LABEL DB SIGNAL_TEXT: the poison run failed for good with the message, the others done
# with the local run's bytes, status names it, and a retry without the fault gives the local run.
poisoned() {
  local label="$1" db="$2" sig="$3"
  local want="the process died 3 times while this run was running (last: $sig)"
  [ "$(q "$db" "SELECT state || ' ' || attempts || ' ' || error FROM runs WHERE run_id = '$poison'" | tr -d '"')" = "failed 3 $want" ] &&
    ok || bad "$label: poison run: $(q "$db" "SELECT state, attempts, error FROM runs WHERE run_id = '$poison'")"
  [ "$(q "$db" "SELECT count(*) FROM runs WHERE $others AND state = 'done'")" = 3 ] && ok ||
    bad "$label: other runs: $("$bin" status --db "$db" 2>&1)"
  same_rows "$tmp/local.sqlite" "$db" "$label: other runs differ from local" 3 \
    "SELECT run_id, name, value FROM results WHERE $others AND name NOT IN ('wall_seconds', 'setup_seconds', 'particle_steps_per_second') ORDER BY 1, 2" \
    "SELECT run_id, name, hex(data) FROM series WHERE $others ORDER BY 1, 2"
  "$bin" status --db "$db" >"$tmp/status.log" 2>&1
  grep -q "failed  $poison  (3 attempts): $want" "$tmp/status.log" && ok || bad "$label: status: $(cat "$tmp/status.log")"
  "$bin" status --db "$db" --all-final >/dev/null && ok || bad "$label: the poison run is not final"
  # Final: a plain resume leaves it; --retry-failed (the fault gone) runs it to the local bytes.
  "$bin" resume --db "$db" --threads 2 >"$tmp/again.log" 2>&1
  grep -q "0 runs to do" "$tmp/again.log" && ok || bad "$label: a plain resume retried it: $(cat "$tmp/again.log")"
  "$bin" resume --db "$db" --threads 2 --retry-failed >"$tmp/retry.log" 2>&1 && grep -q "1 failed runs get new attempts" "$tmp/retry.log" &&
    ok || bad "$label: resume --retry-failed: $(cat "$tmp/retry.log")"
  same_rows "$tmp/local.sqlite" "$db" "$label: retried campaign differs from local" 4 \
    "SELECT run_id, state FROM runs ORDER BY 1" \
    "SELECT run_id, name, hex(data) FROM series ORDER BY 1, 2"
}

# local LABEL HOOK THREADS SIG_TEXT EXIT: run + up to 3 resumes with the hook; each session but
# the last must die of the signal (exit EXIT) with the poison run left running (the crash landed
# mid-run), the last one fails it and finishes the others (exit 1: a run failed).
local_case() {
  local label="$1" hook="$2" threads="$3" sig="$4" code="$5" db="$tmp/$1.sqlite" k rc
  PIPEFLOW_FAULT_CRASH_RUN="$hook" "$bin" run "$tmp/spec.json" --db "$db" --threads "$threads" --checkpoint-every 0.05 \
    >"$tmp/$label-0.log" 2>&1; rc=$?
  for k in 1 2 3; do
    [ $rc = "$code" ] && [ "$(q "$db" "SELECT state FROM runs WHERE run_id = '$poison'")" = running ] && ok ||
      bad "$label: session $((k - 1)) did not die of the fault: exit $rc: $(tail -3 "$tmp/$label-$((k - 1)).log")"
    PIPEFLOW_FAULT_CRASH_RUN="$hook" "$bin" resume --db "$db" --threads "$threads" --checkpoint-every 0.05 \
      >"$tmp/$label-$k.log" 2>&1; rc=$?
    [ "$(q "$db" "SELECT state FROM runs WHERE run_id = '$poison'")" = failed ] && break
  done
  [ "$k" = 3 ] && [ $rc = 1 ] && ok || bad "$label: failed after resume $k, exit $rc: $(tail -3 "$tmp/$label-$k.log")"
  poisoned "$label" "$db" "$sig"
}
local_case segv "$poison" 2 "signal 11, SIGSEGV" 139
grep -q "fatal signal 11 (SIGSEGV) while run $poison was running" "$tmp/segv-0.log" && ok ||
  bad "the crash handler did not name the run: $(tail -3 "$tmp/segv-0.log")"
# SIGKILL cannot be caught: nothing names the run, and the run in flight that got no further than
# at its previous death is blamed. One engine, so that no other run is in flight with it.
local_case kill "$poison:KILL" 1 "signal not recorded: SIGKILL, or a death outside this process's handlers" 137

# A run killed from outside while it is moving keeps the attempt rule: killed three times, each
# time after a checkpoint of that session (frozen first and looked at again, so that the kill
# lands where the check was made), no run is failed, and the campaign ends with the local bytes.
# Longer runs, so that every kill finds one moving.
sed 's/"duration": 0.06/"duration": 0.6/' "$tmp/spec.json" >"$tmp/long.json"
"$bin" run "$tmp/long.json" --db "$tmp/long-local.sqlite" --threads 2 >/dev/null 2>&1 || bad "local run of the long campaign"
db="$tmp/moving.sqlite"
"$bin" run "$tmp/long.json" --db "$db" --threads 1 --max-runs 0 >/dev/null 2>&1
moved=0
for k in 1 2 3; do
  "$bin" resume --db "$db" --threads 1 --checkpoint-every 0.05 >"$tmp/moving-$k.log" 2>&1 &
  pid=$!
  # a checkpoint of this session (newer than every one before it) of a run still running
  fresh="SELECT count(*) FROM runs AS r JOIN checkpoints AS c USING (run_id) WHERE r.state = 'running' AND c.id > $(q "$db" "SELECT coalesce(max(id), 0) FROM checkpoints")"
  # Seen, the session is frozen and looked at again; a run that ended between the two looks (a
  # loaded machine) lets it go on to the next look rather than count a kill between runs.
  landed=0
  for _ in $(seq 1 400); do
    kill -0 $pid 2>/dev/null || break
    if [ "$(q "$db" "$fresh")" -gt 0 ]; then
      kill -STOP $pid 2>/dev/null
      [ "$(q "$db" "$fresh")" -gt 0 ] && { landed=1; break; }
      kill -CONT $pid 2>/dev/null
    fi
    sleep 0.02
  done
  moved=$((moved + landed))
  kill -KILL $pid 2>/dev/null; wait $pid 2>/dev/null
done
"$bin" resume --db "$db" --threads 2 >"$tmp/moving-end.log" 2>&1 && ok || bad "moving: final resume: $(tail -3 "$tmp/moving-end.log")"
[ $moved = 3 ] && ok || bad "moving: only $moved of 3 kills landed on a running run with a checkpoint"
[ "$(q "$db" "SELECT count(*) FROM runs WHERE state = 'failed'")" = 0 ] && ok || bad "moving: a run was failed"
same_rows "$tmp/long-local.sqlite" "$db" "moving: differs from local" 4 "SELECT run_id, state FROM runs ORDER BY 1" \
  "SELECT run_id, name, hex(data) FROM series ORDER BY 1, 2"

# MPI: the worker rank that runs the poison run dies; mpirun ends the job. Each `resume --mpi`
# counts the death (nothing recorded it on rank 0: the run that made no progress is blamed).
if [ -n "$mpiexec" ]; then
  mpi=(timeout 120 "$mpiexec" --oversubscribe -n 3)
  [ "$(id -u)" -eq 0 ] && mpi+=(--allow-run-as-root)
  db="$tmp/mpi.sqlite"
  PIPEFLOW_FAULT_CRASH_RUN="$poison" "${mpi[@]}" -x PIPEFLOW_FAULT_CRASH_RUN "$bin" run "$tmp/spec.json" --mpi --db "$db" \
    --threads 1 --checkpoint-every 0.05 >"$tmp/mpi-0.log" 2>&1; rc=$?
  for k in 1 2 3; do
    [ $rc -ne 0 ] && [ "$(q "$db" "SELECT state FROM runs WHERE run_id = '$poison'")" = running ] && ok ||
      bad "mpi: session $((k - 1)) did not die of the fault: exit $rc: $(tail -3 "$tmp/mpi-$((k - 1)).log")"
    PIPEFLOW_FAULT_CRASH_RUN="$poison" "${mpi[@]}" -x PIPEFLOW_FAULT_CRASH_RUN "$bin" resume --mpi --db "$db" \
      --threads 1 --checkpoint-every 0.05 >"$tmp/mpi-$k.log" 2>&1; rc=$?
    [ "$(q "$db" "SELECT state FROM runs WHERE run_id = '$poison'")" = failed ] && break
  done
  [ "$k" = 3 ] && [ $rc = 1 ] && ok || bad "mpi: failed after resume $k, exit $rc: $(tail -3 "$tmp/mpi-$k.log")"
  grep -q "fatal signal 11 (SIGSEGV) while run $poison was running" "$tmp/mpi-0.log" && ok ||
    bad "mpi: the worker's crash handler did not name the run: $(tail -3 "$tmp/mpi-0.log")"
  poisoned mpi "$db" "signal not recorded: SIGKILL, or a death outside this process's handlers"
fi

e2e_verdict
