#!/usr/bin/env bash
# End-to-end campaign test: a small campaign on 2 threads killed with SIGKILL several times
# (mid-run, with checkpoints every 0.3 s) and resumed must end exactly like an uninterrupted run:
# every run done, none repeated, identical results and series, PRAGMA integrity_check ok.
# Also: status/query while a campaign runs, a second `run` on the same database refuses, and a
# bad spec writes nothing.
# Usage: campaign_test.sh PIPEFLOW_BINARY
set -uo pipefail
bin="$1"
tmp="$(mktemp -d)"; trap 'kill $(jobs -p) 2>/dev/null; rm -rf "$tmp"' EXIT
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"

cat >"$tmp/spec.json" <<'J'
{"name": "e2e", "base": {"pipe": {"length": 0.05, "aspect_ratio": 4},
  "initial": {"radial_speed": 0.2},
  "time": {"duration": 0.12, "transient": 0.04, "sample_interval": 0.002}},
 "grid": {"volume_fraction": [0.15, 0.3, 0.45], "pipe.texture": [{"kind": "none"}, {"kind": "rings", "pitch": 0.01}]}}
J

# 1. Uninterrupted reference.
"$bin" run "$tmp/spec.json" --db "$tmp/ref.sqlite" --threads 2 >"$tmp/ref.log" 2>&1 || bad "reference run failed: $(tail -3 "$tmp/ref.log")"

# 2. Killed with SIGKILL at several moments, resumed each time.
"$bin" run "$tmp/spec.json" --db "$tmp/kill.sqlite" --threads 2 --checkpoint-every 0.3 >"$tmp/kill.log" 2>&1 &
pid=$!
sleep 1.5
# status and query work while the campaign runs in another process.
"$bin" status --db "$tmp/kill.sqlite" --json >"$tmp/status.json" 2>&1 && grep -q '"running"' "$tmp/status.json" && ok || bad "status during run: $(cat "$tmp/status.json")"
"$bin" query --db "$tmp/kill.sqlite" --format csv >"$tmp/q.csv" 2>&1 && head -1 "$tmp/q.csv" | grep -q "^run_id,pipe.texture,volume_fraction,state" && ok || bad "query during run: $(head -2 "$tmp/q.csv")"
# A second runner on the same database refuses.
if "$bin" run "$tmp/spec.json" --db "$tmp/kill.sqlite" >"$tmp/second.log" 2>&1; then bad "second run did not refuse"; else
  grep -q "another pipeflow process" "$tmp/second.log" && ok || bad "second run message: $(cat "$tmp/second.log")"; fi
kill -9 $pid; wait $pid 2>/dev/null
# A run left `running` by a killed process shows the kill landed mid-run (its attempt is given back
# on resume, so attempts cannot show it afterwards).
running_after_kill() { "$bin" query --db "$tmp/kill.sqlite" --sql "SELECT count(*) FROM runs WHERE state = 'running'" --format csv | tail -1; }
midrun=0; [ "$(running_after_kill)" -gt 0 ] && midrun=$((midrun + 1))
# Ctrl-C: running engines checkpoint and stop, exit code 130, the runs go back to pending.
"$bin" resume --db "$tmp/kill.sqlite" --threads 2 --checkpoint-every 100 >"$tmp/int.log" 2>&1 &
pid=$!; sleep 1.5; kill -INT $pid; wait $pid; rc=$?
n=$("$bin" query --db "$tmp/kill.sqlite" --sql "SELECT count(*) FROM runs WHERE state = 'running'" --format csv | tail -1)
if [ $rc -eq 130 ] && grep -q "interrupted (checkpointed)" "$tmp/int.log" && [ "$n" = "0" ]; then ok; else
  bad "Ctrl-C: exit $rc, running $n: $(tail -3 "$tmp/int.log")"; fi
for delay in 1.2 0.7 1.9 0.4; do
  "$bin" resume --db "$tmp/kill.sqlite" --threads 2 --checkpoint-every 0.3 >>"$tmp/kill.log" 2>&1 &
  pid=$!; sleep $delay; kill -9 $pid 2>/dev/null; wait $pid 2>/dev/null
  [ "$(running_after_kill)" -gt 0 ] && midrun=$((midrun + 1))
done
"$bin" resume --db "$tmp/kill.sqlite" --threads 2 --checkpoint-every 0.3 >>"$tmp/kill.log" 2>&1 || bad "final resume failed"

# 3. Compare.
"$bin" status --db "$tmp/kill.sqlite" --json >"$tmp/final.json"
python3 - "$tmp/final.json" <<'PY' && ok || bad "not all done: $(cat "$tmp/final.json")"
import json, sys
c = json.load(open(sys.argv[1]))[0]
sys.exit(0 if c["done"] == 6 and c["pending"] == 0 and c["running"] == 0 and c["failed"] == 0 else 1)
PY
q="SELECT r.run_id, r.name, r.value FROM results r ORDER BY r.run_id, r.name"
s="SELECT run_id, name, hex(data) FROM series ORDER BY run_id, name"
m="SELECT run_id, name, rows, cols, hex(data) FROM maps ORDER BY run_id, name"
same_rows "$tmp/ref.sqlite" "$tmp/kill.sqlite" "results differ after kill/resume" 6 "$q" "$s" "$m"
"$bin" query --db "$tmp/kill.sqlite" --sql "PRAGMA integrity_check" --format csv | grep -qx "ok" && ok || bad "integrity_check"
n=$("$bin" query --db "$tmp/kill.sqlite" --sql "SELECT count(*) FROM checkpoints" --format csv | tail -1)
[ "$n" = "0" ] && ok || bad "orphaned checkpoints: $n"
n=$("$bin" query --db "$tmp/kill.sqlite" --sql "SELECT count(*) FROM runs WHERE finished_at IS NULL OR state <> 'done'" --format csv | tail -1)
[ "$n" = "0" ] && ok || bad "runs not finished exactly once: $n"
# Some kill landed mid-run (otherwise the test proves little), and the kills used up no attempt:
# every run was claimed by the session that finished it, once.
[ "$midrun" -gt 0 ] && ok || bad "no kill left a run running (no run was ever interrupted)"
n=$("$bin" query --db "$tmp/kill.sqlite" --sql "SELECT count(*) FROM runs WHERE attempts <> 1" --format csv | tail -1)
[ "$n" = "0" ] && ok || bad "$n runs with attempts other than 1 after kills and resumes (an interruption was counted)"

# 4. Running the finished campaign again repeats nothing.
"$bin" run "$tmp/spec.json" --db "$tmp/kill.sqlite" >"$tmp/again.log" 2>&1 && grep -q "0 runs to do" "$tmp/again.log" && ok || bad "rerun repeated work: $(cat "$tmp/again.log")"

# 5. A bad spec is refused before anything is written.
echo '{"name": "bad", "grid": {"volume_fraction": [0.2, 0.9]}}' >"$tmp/bad.json"
if "$bin" run "$tmp/bad.json" --db "$tmp/bad.sqlite" 2>"$tmp/bad.err"; then bad "bad spec accepted"; else
  grep -q "grid.volume_fraction\[1\]" "$tmp/bad.err" && [ ! -e "$tmp/bad.sqlite" ] && ok || bad "bad spec: $(cat "$tmp/bad.err")"; fi

# 6. export writes the series and maps of a run.
id=$("$bin" query --db "$tmp/kill.sqlite" --sql "SELECT run_id FROM runs LIMIT 1" --format csv | tail -1)
"$bin" export --db "$tmp/kill.sqlite" --run "$id" --out "$tmp/export" >/dev/null && [ -s "$tmp/export/timeseries.csv" ] && [ -s "$tmp/export/density_s0.csv" ] && ok || bad "export"

e2e_verdict
