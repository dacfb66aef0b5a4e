#!/usr/bin/env bash
# MPI mode (docs/cluster.md "MPI"): `mpirun --oversubscribe -n 3 pipeflow run SPEC --mpi` (rank 0 keeps the
# database, 2 worker ranks) gives exactly the results of a local run, byte for byte; a worker rank
# killed with SIGKILL part-way (mpirun then ends the job), followed by `resume --mpi`, continues the
# runs from their newest checkpoints and equals the local run too; under mpirun --enable-recovery
# the same kill is survived in-session (rank 0 hands the dead rank's run to the other worker); a
# refined campaign runs its rounds in one MPI session and equals the local one; a bad spec or a
# single rank under --mpi exits 2 and writes nothing; --help documents --mpi.
# Usage: mpi_test.sh PIPEFLOW_BINARY [MPIEXEC]
set -uo pipefail
export LC_ALL=C  # sort and SQLite order run ids alike
bin="$1"
mpiexec="${2:-mpirun}"
tmp="$(mktemp -d)"; trap 'kill $(jobs -p) 2>/dev/null; rm -rf "$tmp"' EXIT
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
mpi=(timeout 120 "$mpiexec" --oversubscribe -n 3)  # timeout: a hung job fails the test instead of stalling ctest
[ "$(id -u)" -eq 0 ] && mpi+=(--allow-run-as-root)   # containers often run tests as root
q() { "$bin" query --db "$1" --sql "$2" --format csv | tail -1; }

cat >"$tmp/spec.json" <<'J'
{"name": "mp", "base": {"pipe": {"length": 0.05, "aspect_ratio": 4}, "initial": {"radial_speed": 0.2},
  "time": {"duration": 0.06, "transient": 0.02, "sample_interval": 0.002}},
 "grid": {"volume_fraction": [0.15, 0.3, 0.45], "initial.seed": [1, 2]}}
J
same_as_local() {  # same_as_local DB LABEL: results, series and maps equal the local run's bytes
  same_rows "$tmp/local.sqlite" "$1" "$2 differs from local" 6 "SELECT run_id, name, value FROM results ORDER BY 1, 2" \
    "SELECT run_id, name, hex(data) FROM series ORDER BY 1, 2" "SELECT run_id, name, hex(data) FROM maps ORDER BY 1, 2"
}

# kill_rank1_once_checkpointed LOG DB: waits until rank 1's current run (the last one rank 0 handed
# it, from LOG) has a checkpoint in DB and is still running, then SIGKILLs rank 1; sets victim
# (pid) and victim_run. Rank 1 is frozen (SIGSTOP) before the check and given 0.3 s for rank 0 to
# store what it had already sent: a run that finishes between an unfrozen check and the kill (seen
# in CI, 18 Dec) would leave no checkpointed run behind. If the check fails it is thawed (SIGCONT).
current_run_of_rank1() { sed -n 's/^pipeflow: run \([0-9a-f]*\) \(starts\|resumes from .*\) on rank 1$/\1/p' "$1" | tail -1; }
kill_rank1_once_checkpointed() {
  local log="$1" db="$2" pid="" run="" _
  victim=""; victim_run=""
  for _ in $(seq 1 600); do
    sleep 0.05
    pid="$(sed -n 's/^pipeflow\[rank 1\]: worker pid \([0-9]*\),.*/\1/p' "$log" | head -1)"
    run="$(current_run_of_rank1 "$log")"
    [ -n "$pid" ] && [ -n "$run" ] && [ -f "$db" ] || continue
    [ "$(q "$db" "SELECT count(*) FROM runs JOIN checkpoints USING (run_id) WHERE run_id = '$run' AND state = 'running'" 2>/dev/null)" -gt 0 ] 2>/dev/null || continue
    kill -STOP "$pid" 2>/dev/null || continue
    sleep 0.3
    if [ "$(current_run_of_rank1 "$log")" = "$run" ] &&
       [ "$(q "$db" "SELECT count(*) FROM runs JOIN checkpoints USING (run_id) WHERE run_id = '$run' AND state = 'running'" 2>/dev/null)" -gt 0 ] 2>/dev/null; then
      kill -9 "$pid" && victim="$pid" && victim_run="$run"
      return
    fi
    kill -CONT "$pid" 2>/dev/null
  done
}

t0=$SECONDS
"$bin" run "$tmp/spec.json" --db "$tmp/local.sqlite" --threads 1 >"$tmp/local.log" 2>&1 || bad "local run: $(cat "$tmp/local.log")"

# 1. An MPI run equals the local run.
"${mpi[@]}" "$bin" run "$tmp/spec.json" --mpi --db "$tmp/mpi.sqlite" --threads 1 >"$tmp/mpi.log" 2>&1
rc=$?
[ $rc = 0 ] && grep -q "6 runs to do on 2 MPI worker ranks" "$tmp/mpi.log" && ok || bad "mpi run (exit $rc): $(tail -20 "$tmp/mpi.log")"
[ "$(grep -c "worker pid" "$tmp/mpi.log")" = 2 ] && ok || bad "expected 2 worker ranks: $(grep worker "$tmp/mpi.log")"
[ "$(q "$tmp/mpi.sqlite" "SELECT count(*) FROM runs WHERE state = 'done'")" = 6 ] && ok || bad "mpi run: not 6 runs done"
[ "$(q "$tmp/mpi.sqlite" "SELECT count(*) FROM checkpoints")" = 0 ] && ok || bad "mpi run: checkpoints left after finish"
same_as_local "$tmp/mpi.sqlite" "mpi run"
echo "mpi run: $((SECONDS - t0)) s so far"

# 1b. A refined campaign (tests/e2e/refine_test.sh's spec: 4 base runs, 2 rounds, max_runs 8)
# under MPI: rank 0 registers each round once the one before is final and hands it out in the same
# session; the runs, their grid values (refine_round included) and the results equal the local ones.
cat >"$tmp/refine.json" <<'J'
{"name": "refine-mpi", "base": {"pipe": {"length": 0.05}, "initial": {"radial_speed": 0.2},
  "time": {"duration": 0.06, "transient": 0.02, "sample_interval": 0.002}},
 "grid": {"volume_fraction": [0.15, 0.45], "pipe.aspect_ratio": [4, 6]},
 "refine": {"axes": ["volume_fraction", "pipe.aspect_ratio"], "by": "mass_flux_mean", "rounds": 2, "max_runs": 8}}
J
"$bin" run "$tmp/refine.json" --db "$tmp/refine-local.sqlite" --threads 1 >"$tmp/refine-local.log" 2>&1 ||
  bad "local refined run: $(tail -5 "$tmp/refine-local.log")"
"${mpi[@]}" "$bin" run "$tmp/refine.json" --mpi --db "$tmp/refine-mpi.sqlite" --threads 1 >"$tmp/refine-mpi.log" 2>&1
rc=$?
[ $rc = 0 ] && [ "$(grep -c "more runs: the next round" "$tmp/refine-mpi.log")" = 2 ] && ok ||
  bad "refined campaign under mpi (exit $rc; expected two further rounds): $(tail -20 "$tmp/refine-mpi.log")"
same_rows "$tmp/refine-local.sqlite" "$tmp/refine-mpi.sqlite" "refined under mpi differs from local" 12 \
  "SELECT run_id, grid_json FROM campaign_runs ORDER BY 1" "SELECT run_id, state FROM runs ORDER BY 1" \
  "SELECT run_id, name, value FROM results ORDER BY 1, 2"
echo "refined campaign under mpi: $(q "$tmp/refine-mpi.sqlite" "SELECT count(*) FROM runs WHERE state = 'done'") runs done ($((SECONDS - t0)) s so far)"

# 2. A worker rank killed with SIGKILL while both workers' runs have checkpoints; mpirun then ends
# the job (the other ranks get SIGTERM). The killed rank's run stays `running` with its checkpoints;
# resume --mpi continues every unfinished run from its newest checkpoint and ends equal to local.
"${mpi[@]}" "$bin" run "$tmp/spec.json" --mpi --db "$tmp/kill.sqlite" --threads 1 --checkpoint-every 0.2 >"$tmp/kill.log" 2>&1 &
job=$!
kill_rank1_once_checkpointed "$tmp/kill.log" "$tmp/kill.sqlite"
[ -n "$victim" ] && ok || bad "rank 1 was not killed: $(cat "$tmp/kill.log")"
wait $job; rc=$?
[ $rc != 0 ] && ok || bad "mpirun exited 0 although a worker was killed"
[ "$(q "$tmp/kill.sqlite" "SELECT count(*) FROM runs JOIN checkpoints USING (run_id) WHERE run_id = '$victim_run' AND state = 'running'")" -gt 0 ] && ok ||
  bad "the killed rank's run $victim_run is not left running with its checkpoints: $(cat "$tmp/kill.log")"
"$bin" query --db "$tmp/kill.sqlite" --format csv \
  --sql "SELECT run_id, max(step) FROM checkpoints JOIN runs USING (run_id) WHERE state != 'done' GROUP BY run_id ORDER BY 1" |
  tail -n +2 >"$tmp/newest.csv"
echo "killed rank 1 (pid $victim, run $victim_run); mpirun exit $rc; checkpoints of unfinished runs (run,step): $(tr '\n' ' ' <"$tmp/newest.csv")"
"${mpi[@]}" "$bin" resume --db "$tmp/kill.sqlite" --mpi --threads 1 >"$tmp/resume.log" 2>&1
rc=$?
[ $rc = 0 ] && ok || bad "resume --mpi (exit $rc): $(tail -20 "$tmp/resume.log")"
sed -n 's/^pipeflow: run \([0-9a-f]*\) resumes from its checkpoint at step \([0-9]*\) on rank.*/\1,\2/p' "$tmp/resume.log" | sort >"$tmp/resumed.csv"
grep -q "^$victim_run," "$tmp/newest.csv" && cmp -s "$tmp/newest.csv" "$tmp/resumed.csv" && ok ||
  bad "runs did not all resume from their newest checkpoints: expected $(cat "$tmp/newest.csv"), got $(cat "$tmp/resumed.csv")"
echo "resume --mpi: $(wc -l <"$tmp/resumed.csv") runs continued from their newest checkpoints"
[ "$(q "$tmp/kill.sqlite" "SELECT count(*) FROM runs WHERE state = 'done'")" = 6 ] && ok || bad "after resume: not 6 runs done"
same_as_local "$tmp/kill.sqlite" "killed + resumed"

# 2b. The same kill under mpirun --enable-recovery (Open MPI keeps the job when a rank dies): rank 0
# takes the silent rank for dead after --worker-timeout, hands its run to the other worker from its
# last checkpoint, and the session ends with every run done (exit 0), equal to local.
"${mpi[@]}" --enable-recovery "$bin" run "$tmp/spec.json" --mpi --db "$tmp/rec.sqlite" --threads 1 --checkpoint-every 0.2 \
  --worker-timeout 3 >"$tmp/rec.log" 2>&1 &
job=$!
kill_rank1_once_checkpointed "$tmp/rec.log" "$tmp/rec.sqlite"
[ -n "$victim" ] && ok || bad "recovery: rank 1 was not killed: $(cat "$tmp/rec.log")"
wait $job; rc=$?
[ $rc = 0 ] && grep -q "rank 1 silent for 3 s: taken for dead" "$tmp/rec.log" && grep -q "run $victim_run resumes from its checkpoint at step [1-9][0-9]* on rank 2" "$tmp/rec.log" &&
  ok || bad "recovery: exit $rc: $(cat "$tmp/rec.log")"
[ "$(q "$tmp/rec.sqlite" "SELECT count(*) FROM runs WHERE state = 'done'")" = 6 ] && ok || bad "recovery: not 6 runs done"
same_as_local "$tmp/rec.sqlite" "recovered in-session"
echo "recovery in-session: killed rank 1 (run $victim_run); $(grep "run $victim_run resumes" "$tmp/rec.log") ($((SECONDS - t0)) s so far)"

# Snapshots (output.vtk_every): the workers write them beside rank 0's results file,
# the same files, byte for byte, as a local run.
sed 's/"initial": {"radial_speed": 0.2}/"initial": {"radial_speed": 0.2}, "output": {"vtk_every": 20000}/; s/"initial.seed": \[1, 2\]/"initial.seed": [1]/' \
  "$tmp/spec.json" >"$tmp/vtk.json"
"$bin" run "$tmp/vtk.json" --db "$tmp/vtk-local.sqlite" --threads 1 >/dev/null 2>&1 || bad "local run with snapshots"
"${mpi[@]}" "$bin" run "$tmp/vtk.json" --mpi --db "$tmp/vtk-mpi.sqlite" --threads 1 >"$tmp/vtk.log" 2>&1 || bad "mpi run with snapshots: $(cat "$tmp/vtk.log")"
n=0
for f in "$tmp"/vtk-local.vtk/*/*; do
  cmp -s "$f" "$tmp/vtk-mpi.vtk/${f#"$tmp"/vtk-local.vtk/}" && n=$((n + 1)) || bad "snapshot ${f#"$tmp"/} differs under --mpi"
done
[ "$n" = $((3 * (7 + 3))) ] && ok || bad "snapshots under --mpi: $n files equal, expected 30"

# 3. Bad input under --mpi: exit 2, the field named, nothing written; one rank is refused too.
sed 's/"aspect_ratio": 4/"aspect_ratio": 0.5/' "$tmp/spec.json" >"$tmp/bad.json"
"${mpi[@]}" "$bin" run "$tmp/bad.json" --mpi --db "$tmp/bad.sqlite" --threads 1 >"$tmp/bad.log" 2>&1
rc=$?
[ $rc = 2 ] && grep -q "aspect_ratio" "$tmp/bad.log" && [ ! -e "$tmp/bad.sqlite" ] && ok || bad "bad spec under --mpi: exit $rc, $(cat "$tmp/bad.log")"
"${mpi[@]}" "$bin" resume --db "$tmp/missing.sqlite" --mpi >"$tmp/missing.log" 2>&1
rc=$?
[ $rc = 2 ] && grep -q "no such results database" "$tmp/missing.log" && [ ! -e "$tmp/missing.sqlite" ] && ok || bad "resume --mpi of a missing db: exit $rc, $(cat "$tmp/missing.log")"
one=(timeout 60 "$mpiexec" -n 1); [ "$(id -u)" -eq 0 ] && one+=(--allow-run-as-root)
"${one[@]}" "$bin" run "$tmp/spec.json" --mpi --db "$tmp/one.sqlite" >"$tmp/one.log" 2>&1
rc=$?
[ $rc = 2 ] && grep -q "needs at least 2 MPI ranks" "$tmp/one.log" && [ ! -e "$tmp/one.sqlite" ] && ok || bad "one rank: exit $rc, $(cat "$tmp/one.log")"

# 4. --help documents it.
"$bin" run --help | grep -q -- "--mpi" && "$bin" resume --help | grep -q -- "--mpi" && ok || bad "--help does not document --mpi"
e2e_verdict "($((SECONDS - t0)) s)"
