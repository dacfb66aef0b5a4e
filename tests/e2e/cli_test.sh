#!/usr/bin/env bash
# End-to-end checks of the binary: --help everywhere, JSON output, bad input gives a clear error
# naming the field, a non-zero exit code, and writes nothing.
# Usage: cli_test.sh PIPEFLOW_BINARY REPO_ROOT
set -uo pipefail
bin="$1"; root="$2"
tmp="$(mktemp -d)"; trap 'rm -rf "$tmp"' EXIT
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"

# expect_error NAME EXPECTED_TEXT -- ARGS...: non-zero exit, stderr contains the text, no output dir.
expect_error() {
  local name="$1" text="$2"; shift 3
  local out="$tmp/out-$name"
  "$bin" "$@" --out "$out" >"$tmp/stdout" 2>"$tmp/stderr"; local rc=$?
  if [ $rc -eq 0 ]; then bad "$name: exit code 0"; return; fi
  if ! grep -qF -- "$text" "$tmp/stderr"; then bad "$name: stderr lacks '$text': $(cat "$tmp/stderr")"; return; fi
  if [ -e "$out" ]; then bad "$name: wrote $out"; return; fi
  ok
}

# A bad PIPEFLOW_SIMD (the SIMD cap, docs/performance.md) is refused before any command runs: exit 2,
# the variable and its value named, nothing written; an accepted cap is reported in summary.json.
PIPEFLOW_SIMD=avx9 "$bin" simulate "$root/campaigns/scenes/quickstart.json" --out "$tmp/out-simd" \
  >"$tmp/stdout" 2>"$tmp/stderr"; rc=$?
if [ $rc -eq 2 ] && grep -qF "PIPEFLOW_SIMD = 'avx9'" "$tmp/stderr" && [ ! -e "$tmp/out-simd" ]; then ok
else bad "PIPEFLOW_SIMD=avx9: rc $rc, $(cat "$tmp/stderr")"; fi
PIPEFLOW_SIMD=sse2 "$bin" simulate "$root/campaigns/scenes/quickstart.json" --quiet --out "$tmp/out-sse2" \
  --set time.duration=0.03 --set time.transient=0 >/dev/null 2>&1 &&
  grep -q '"engine_simd": "sse2"' "$tmp/out-sse2/summary.json" && ok || bad "PIPEFLOW_SIMD=sse2 not reported"

# Threads inside a run (docs/performance.md, "Issue 16: threads inside a run"): a bad PIPEFLOW_THREAD_MIN_GRAINS
# is refused like a bad SIMD cap; `simulate --threads 2` on a run threaded whatever its size (the
# variable at 0) reports 2 threads and writes the 1-thread run's files byte for byte.
PIPEFLOW_THREAD_MIN_GRAINS=lots "$bin" simulate "$root/campaigns/scenes/quickstart.json" --out "$tmp/out-tmg" \
  >"$tmp/stdout" 2>"$tmp/stderr"; rc=$?
if [ $rc -eq 2 ] && grep -qF "PIPEFLOW_THREAD_MIN_GRAINS = 'lots'" "$tmp/stderr" && [ ! -e "$tmp/out-tmg" ]; then ok
else bad "PIPEFLOW_THREAD_MIN_GRAINS=lots: rc $rc, $(cat "$tmp/stderr")"; fi
for t in 1 2; do
  PIPEFLOW_THREAD_MIN_GRAINS=0 "$bin" simulate "$root/campaigns/scenes/quickstart.json" --quiet --threads $t \
    --out "$tmp/out-t$t" --set time.duration=0.05 --set time.transient=0 >/dev/null 2>&1 || bad "simulate --threads $t"
done
grep -q '"engine_threads": 2' "$tmp/out-t2/summary.json" && ok || bad "simulate --threads 2: engine_threads not 2"
same=1
for f in "$tmp"/out-t1/*; do
  case "$(basename "$f")" in summary.json) continue;; esac  # it holds the wall time
  cmp -s "$f" "$tmp/out-t2/$(basename "$f")" || { same=0; bad "simulate --threads 2: $(basename "$f") differs"; }
done
[ $same -eq 1 ] && ok

for sub in "" simulate collide calibrate; do
  if "$bin" $sub --help >"$tmp/help" 2>&1 && grep -q -i "usage" "$tmp/help"; then ok; else bad "--help for '$sub'"; fi
done

# calibrate --json: the e = 0.5 anchor of the contact reference notes §1b (docs/validation.md;
# A_n = 2.137032e-5 s at 0.15 m/s).
"$bin" calibrate --json >"$tmp/cal.json" || bad "calibrate exit"
python3 -c "import json,sys; j=json.load(open('$tmp/cal.json')); sys.exit(0 if abs(j['dissipation_a_n']-2.137032e-5)<2e-11 and abs(j['b']-0.46536)<1e-5 else 1)" \
  && ok || bad "calibrate values: $(cat "$tmp/cal.json")"

# collide --json has the documented fields, and the law's restitution: 2 m/s at 60 deg on the
# wall is v_n = 1 m/s, where a brilliantov grain of the default material (e = 0.5 at 0.15 m/s for
# a pair) has e = 0.428818 against a wall of its material (contact reference notes §1b appendix, "same
# A for sphere-WALL contact", A from v_ref = 0.15). Tolerance: velocity Verlet's bias at the
# default dt, 1.54e-3 relative at most with N = t_c/dt = 202 steps per contact (docs/performance.md,
# the dt table: brilliantov, 1 m/s, 5e-7 s); 1.6e-3, with N >= 202 required (it falls with N).
"$bin" collide --json --speed 2 --angle 60 --target wall >"$tmp/col.json" || bad "collide exit"
python3 - "$tmp/col.json" <<'PY' && ok || bad "collide: $(cat "$tmp/col.json")"
import json, sys
j = json.load(open(sys.argv[1]))
need = ["normal_restitution", "tangential_restitution", "rebound_angle_deg", "angular_velocity_after",
        "contact_duration", "max_overlap", "max_normal_force"]
missing = [k for k in need if k not in j]
if missing:
    sys.exit(f"missing fields {missing}")
if j["contact_duration"] / j["dt"] < 202:
    sys.exit(f"only {j['contact_duration'] / j['dt']:.0f} steps per contact")
if abs(j["normal_restitution"] / 0.428818 - 1) > 1.6e-3:
    sys.exit(f"e = {j['normal_restitution']}, expected 0.428818")
PY

# A tiny simulate run with --json and --out.
cat >"$tmp/tiny.json" <<'J'
{"volume_fraction": 0.2, "pipe": {"length": 0.05, "aspect_ratio": 4},
 "time": {"duration": 0.002, "transient": 0.001, "sample_interval": 0.0005}}
J
"$bin" simulate "$tmp/tiny.json" --json --quiet --out "$tmp/run" --vtk-every 2000 >"$tmp/sim.json" || bad "simulate exit"
python3 - "$tmp/sim.json" <<'PY' && ok || bad "simulate summary: $(cat "$tmp/sim.json")"
import json, sys
j = json.load(open(sys.argv[1]))
need = ["particles", "texture_spheres", "steps", "sim_time", "wall_seconds", "particle_steps_per_second",
        "total_mass", "mass_flux_mean", "mass_flux_stderr", "mass_flux_final", "max_overlap_ratio"]
sys.exit(0 if all(k in j for k in need) and j["steps"] == 4000 else 1)
PY
for f in timeseries.csv density_s0.csv texture.csv initial.csv scene.json summary.json vtk/grains.pvd \
         vtk/grains_t0000.001000000.vtp vtk/wall.vtp vtk/texture.vtp; do
  [ -s "$tmp/run/$f" ] && ok || bad "missing output $f"
done

# Bad input: each gives a clear error naming the field and value.
printf '{\n  "volume_fraction": 0.2,\n  "pipe": {"length": }\n}\n' >"$tmp/syntax.json"
expect_error syntax "line 3, column 22" -- simulate "$tmp/syntax.json"
echo '{"pipe": {"lenght": 1}}' >"$tmp/unknown.json"
expect_error unknown "pipe.lenght" -- simulate "$tmp/unknown.json"
echo '{"volume_fraction": "high"}' >"$tmp/type.json"
expect_error type "volume_fraction" -- simulate "$tmp/type.json"
echo '{"volume_fraction": 0.7}' >"$tmp/phi.json"
expect_error phi "volume_fraction = 0.7" -- simulate "$tmp/phi.json"
echo '{"pipe": {"aspect_ratio": 0.5}}' >"$tmp/dd.json"
expect_error aspect "pipe.aspect_ratio = 0.5" -- simulate "$tmp/dd.json"
echo '{"material": {"restitution": 1.5}}' >"$tmp/e.json"
expect_error restitution "material.restitution = 1.5" -- simulate "$tmp/e.json"
echo '{"time": {"dt": 1e-4}}' >"$tmp/dt.json"
expect_error dt "Rayleigh time" -- simulate "$tmp/dt.json"
echo '{"pipe": {"texture": {"kind": "helix", "pitch": 0.3}}}' >"$tmp/pitch.json"
expect_error pitch "is not a whole number" -- simulate "$tmp/pitch.json"
expect_error missing "cannot open file" -- simulate "$tmp/does-not-exist.json"

# status --all-done: exit 1 while a run is not done, 0 once all are. A pending run whose stored
# parameters no longer parse as a scene (edited by hand, or written by another version) is marked
# failed with the parse error stored, and the closing summary counts it as failed.
cat >"$tmp/two.json" <<'J'
{"name": "two", "base": {"pipe": {"length": 0.05, "aspect_ratio": 4},
  "time": {"duration": 0.002, "transient": 0.001, "sample_interval": 0.0005}},
 "grid": {"volume_fraction": [0.15, 0.2]}}
J
"$bin" run "$tmp/two.json" --db "$tmp/two.sqlite" --threads 1 --max-runs 1 >"$tmp/two.log" 2>&1 || bad "run --max-runs 1: $(cat "$tmp/two.log")"
"$bin" status --db "$tmp/two.sqlite" --all-done >/dev/null; rc=$?
[ $rc = 1 ] && ok || bad "status --all-done with a pending run: exit $rc"
python3 - "$tmp/two.sqlite" <<'PY' || bad "could not edit the pending run"
import sqlite3, sys
c = sqlite3.connect(sys.argv[1])
c.execute("UPDATE runs SET params_json = replace(params_json, '\"volume_fraction\"', '\"volume_fractoin\"') WHERE state = 'pending'")
c.commit()
PY
"$bin" resume --db "$tmp/two.sqlite" --threads 1 >"$tmp/two-resume.log" 2>&1; rc=$?
state="$("$bin" query --db "$tmp/two.sqlite" --format csv --sql "SELECT state || ':' || (error LIKE '%volume_fractoin%') FROM runs WHERE state != 'done'" | tail -1)"
[ $rc = 1 ] && [ "$state" = "failed:1" ] && grep -q "this session: 0 done, 1 failed" "$tmp/two-resume.log" && ok ||
  bad "unparsable run: exit $rc, state $state: $(cat "$tmp/two-resume.log")"
"$bin" query --db "$tmp/two.sqlite" --format csv --sql "DELETE FROM runs" >/dev/null 2>"$tmp/refused.log"; rc=$?
[ $rc = 2 ] && grep -q "^error: --sql = DELETE FROM runs: " "$tmp/refused.log" && ok || bad "refused query: exit $rc: $(cat "$tmp/refused.log")"
# A table-valued function that only reads (it once failed with "vtable constructor failed").
n="$("$bin" query --db "$tmp/two.sqlite" --format csv --sql "SELECT count(*) FROM runs AS r, json_each(r.params_json) AS p WHERE p.key = 'pipe'" 2>&1 | tail -1)"
[ "$n" = 2 ] && ok || bad "query --sql with json_each: $n"
"$bin" run "$tmp/two.json" --db "$tmp/done.sqlite" --threads 1 >/dev/null 2>&1 && "$bin" status --db "$tmp/done.sqlite" --all-done >/dev/null &&
  ok || bad "status --all-done after a complete run"
# query --columns: only the named columns, in that order; an unknown name is bad input (exit 2).
[ "$("$bin" query --db "$tmp/done.sqlite" --format csv --columns state,volume_fraction | head -2 | tr '\n' ' ')" = "state,volume_fraction done,0.15 " ] &&
  ok || bad "query --columns: $("$bin" query --db "$tmp/done.sqlite" --format csv --columns state,volume_fraction 2>&1 | head -3)"
"$bin" query --db "$tmp/done.sqlite" --columns state,nonesuch >/dev/null 2>"$tmp/cols.log"; rc=$?
[ $rc = 2 ] && grep -q "^error: --columns = nonesuch: no such column" "$tmp/cols.log" && ok || bad "query --columns nonesuch: exit $rc: $(cat "$tmp/cols.log")"

e2e_verdict
