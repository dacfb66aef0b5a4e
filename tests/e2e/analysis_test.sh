#!/usr/bin/env bash
# End-to-end analysis: a tiny binary-mixture campaign, `pipeflow analyze` (idempotent), every
# `pipeflow plot` kind to PNG/SVG/PDF, and bad arguments exiting 2 with the bad value named.
# Usage: analysis_test.sh PIPEFLOW_BINARY
set -uo pipefail
bin="$1"
tmp="$(mktemp -d)"; trap 'rm -rf "$tmp"' EXIT
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"

cat >"$tmp/spec.json" <<'J'
{"name": "e2e-analysis", "base": {
  "species": [{"diameter": 0.0024, "density": 2650, "volume_share": 0.5},
              {"diameter": 0.0016, "density": 2650, "volume_share": 0.5}],
  "pipe": {"length": 0.05, "aspect_ratio": 4},
  "time": {"duration": 0.06, "transient": 0.02, "sample_interval": 0.002}},
 "grid": {"volume_fraction": [0.1, 0.2], "pipe.aspect_ratio": [4, 5],
          "pipe.texture": [{"kind": "none"}, {"kind": "helix", "pitch": 0.025}]}}
J
db="$tmp/a.sqlite"
"$bin" run "$tmp/spec.json" --db "$db" --threads 2 >"$tmp/run.log" 2>&1 || bad "campaign run: $(tail -3 "$tmp/run.log")"

# The scheduler stored the derived scalars when each run finished.
"$bin" query --db "$db" --format csv >"$tmp/q.csv" || bad "query"
for name in flux_trend regime regime_name wave_speed wave_coherence vfd lacey_index texture_frequency bulk_speed; do
  head -1 "$tmp/q.csv" | tr ',' '\n' | grep -qx "$name" && ok || bad "query lacks column $name: $(head -1 "$tmp/q.csv")"
done
before="$("$bin" query --db "$db" --sql "SELECT run_id, name, value FROM results ORDER BY run_id, name" --format csv)"

# analyze: recomputes the same values (idempotent), reports progress and a regime count.
"$bin" analyze --db "$db" >"$tmp/an.out" 2>"$tmp/an.err" && ok || bad "analyze exit: $(cat "$tmp/an.err")"
grep -q "analyzed 8 done runs" "$tmp/an.out" && ok || bad "analyze summary: $(cat "$tmp/an.out")"
grep -q "analyzed 8/8 runs" "$tmp/an.err" && ok || bad "analyze progress: $(cat "$tmp/an.err")"
"$bin" analyze --db "$db" --campaign e2e-analysis --quiet >/dev/null 2>&1 || bad "analyze twice"
after="$("$bin" query --db "$db" --sql "SELECT run_id, name, value FROM results ORDER BY run_id, name" --format csv)"
[ "$before" = "$after" ] && ok || bad "analyze changed stored values (not idempotent)"
run="$("$bin" query --db "$db" --sql "SELECT run_id FROM runs ORDER BY run_id LIMIT 1" --format csv | tail -1)"
"$bin" analyze --db "$db" --run "$run" --json --quiet >"$tmp/an.json" || bad "analyze --run --json"
# Its vfd and vfd_random recomputed here from the run's density maps with the formulas of
# docs/analysis.md ("Segregation: VFD and Lacey index"), independently of analysis/: the window
# mean from t = transient on, over cells of vfd_cell_width. The maps are float32; both sides sum
# the same values in double, in other orders: agreement to 1e-9 relative.
python3 - "$tmp/an.json" "$db" "$run" 0.02 <<'PY' && ok || bad "analyze json: $(head -c 400 "$tmp/an.json")"
import json, math, sqlite3, struct, sys
path, db, run, transient = sys.argv[1], sys.argv[2], sys.argv[3], float(sys.argv[4])
r = json.load(open(path))[run]
if r["regime_name"] not in ("jammed", "steady", "density_waves", "free_fall"):
    sys.exit(f"regime_name {r['regime_name']}")
con = sqlite3.connect(f"file:{db}?mode=ro", uri=True)
maps = {n: (rows, cols, t0, dt, dz, struct.unpack(f"<{rows * cols}f", data)) for n, rows, cols, t0, dt, dz, data in
        con.execute("SELECT name, rows, cols, t0, dt, dz, data FROM maps WHERE run_id = ? AND name IN "
                    "('density_s0', 'density_s1')", (run,))}
(width,) = con.execute("SELECT value FROM results WHERE run_id = ? AND name = 'vfd_cell_width'", (run,)).fetchone()
rows, cols, t0, dt, dz, a = maps["density_s0"]
b = maps["density_s1"][5]
cells = round(cols * dz / width)
vfd, floor = [], []
for i in range(rows):
    if t0 + i * dt < transient - 1e-9 * dt:
        continue
    ca, cb = [0.0] * cells, [0.0] * cells
    for j in range(cols):
        ca[j * cells // cols] += a[i * cols + j] * dz
        cb[j * cells // cols] += b[i * cols + j] * dz
    na, nb = sum(ca), sum(cb)
    vfd.append(0.5 * sum(abs(x / na - y / nb) for x, y in zip(ca, cb)))
    floor.append(0.5 * sum(math.sqrt(2 / math.pi * p * (1 - p) * (1 / na + 1 / nb))
                           for p in ((x + y) / (na + nb) for x, y in zip(ca, cb))))
want = {"vfd": sum(vfd) / len(vfd), "vfd_random": sum(floor) / len(floor)}
off = {k: (r[k], v) for k, v in want.items() if not abs(r[k] - v) <= 1e-9 * v}
if len(vfd) < 5 or cells < 2 or off:
    sys.exit(f"{len(vfd)} rows, {cells} cells; analyze against the recomputation: {off}")
PY

# Every plot kind, every format.
check_png() { [ "$(head -c 8 "$1" | od -An -tx1 | tr -d ' \n')" = "89504e470d0a1a0a" ] && [ "$(stat -c %s "$1")" -gt 5000 ]; }
"$bin" plot phase --db "$db" --x volume_fraction --y pipe.aspect_ratio --metric mass_flux_mean --facet pipe.texture \
  --contours --out "$tmp/phase.png" >/dev/null 2>"$tmp/err" && check_png "$tmp/phase.png" && ok || bad "plot phase png: $(cat "$tmp/err")"
"$bin" plot phase --db "$db" --x volume_fraction --y pipe.aspect_ratio --metric wave_speed --where pipe.texture=none \
  --out "$tmp/phase.svg" >/dev/null 2>"$tmp/err" && grep -q "<svg" "$tmp/phase.svg" && ok || bad "plot phase svg: $(cat "$tmp/err")"
"$bin" plot fundamental --db "$db" --facet pipe.texture --out "$tmp/fd.pdf" --csv "$tmp/fd.csv" >"$tmp/fd.out" 2>"$tmp/err" \
  && [ "$(head -c 5 "$tmp/fd.pdf")" = "%PDF-" ] && ok || bad "plot fundamental pdf: $(cat "$tmp/err")"
head -1 "$tmp/fd.csv" | grep -q "dq_dphi,c_kinematic,predicted_direction,wave_speed" && [ "$(wc -l <"$tmp/fd.csv")" -eq 9 ] \
  && ok || bad "fundamental table: $(cat "$tmp/fd.csv")"
"$bin" plot spacetime --db "$db" --run "$run" --out "$tmp/st.png" >/dev/null 2>"$tmp/err" && check_png "$tmp/st.png" && ok || bad "plot spacetime: $(cat "$tmp/err")"
"$bin" plot vfd --db "$db" --run "$run" --out "$tmp/vfd.png" >/dev/null 2>"$tmp/err" && check_png "$tmp/vfd.png" && ok || bad "plot vfd run: $(cat "$tmp/err")"
"$bin" plot vfd --db "$db" --x volume_fraction --y pipe.aspect_ratio --facet pipe.texture --out "$tmp/vfdc.png" >/dev/null 2>"$tmp/err" \
  && check_png "$tmp/vfdc.png" && ok || bad "plot vfd campaign: $(cat "$tmp/err")"
# plot across (a result across campaigns, mean over the other axes) and plot radial. The same
# campaign twice as two rows; its table (--csv) against the mean computed here from the results.
"$bin" plot across --db "$db" --campaigns e2e-analysis,e2e-analysis --labels a,b --x pipe.texture --growth \
  --metric mass_flux_mean --metric radial_last_third_over_floor --csv "$tmp/across.csv" --out "$tmp/across.png" \
  >/dev/null 2>"$tmp/err" && check_png "$tmp/across.png" && ok || bad "plot across: $(cat "$tmp/err")"
python3 - "$db" "$tmp/across.csv" <<'PY' && ok || bad "plot across table: $(cat "$tmp/across.csv")"
import csv, sqlite3, sys
con = sqlite3.connect(f"file:{sys.argv[1]}?mode=ro", uri=True)
want = [v for (v,) in con.execute(
    "SELECT r.value FROM results r JOIN campaign_grid g ON g.run_id = r.run_id JOIN runs u ON u.run_id = r.run_id "
    "WHERE g.path = 'pipe.texture' AND g.value = '{\"kind\":\"none\"}' AND r.name = 'mass_flux_mean' AND u.state = 'done'")]
rows = [r for r in csv.DictReader(open(sys.argv[2])) if r["level"] == "plain" and r["metric"] == "mass_flux_mean"]
ok = len(want) == 4 and len(rows) == 2 and all(int(r["runs"]) == 4 and abs(float(r["mean"]) - sum(want) / 4) <= 1e-12 * abs(sum(want)) for r in rows)
sys.exit(0 if ok else 1)
PY
"$bin" plot radial --db "$db" --run "$run" --out "$tmp/radial.png" --csv "$tmp/radial.csv" >/dev/null 2>"$tmp/err" \
  && check_png "$tmp/radial.png" && ok || bad "plot radial: $(cat "$tmp/err")"
# The profiles behind it: per species, the bins' density over the section's mean. The bins have equal
# areas, so those ratios average to 1 over the bins of each species (to the CSV's 6 digits).
python3 - "$tmp/radial.csv" <<'PY' && ok || bad "plot radial table: $(head -3 "$tmp/radial.csv")"
import csv, sys
by = {}
for r in csv.DictReader(open(sys.argv[1])):
    by.setdefault(r["species"], []).append(float(r["density_over_mean"]))
sys.exit(0 if by and all(len(v) >= 4 and abs(sum(v) / len(v) - 1) < 1e-5 for v in by.values()) else 1)
PY
"$bin" plot radial --db "$db" --run "$run" --run "$run" --labels "a,b" --overlay --out "$tmp/radial2.png" >/dev/null \
  2>"$tmp/err" && check_png "$tmp/radial2.png" && ok || bad "plot radial --overlay: $(cat "$tmp/err")"
for sub in analyze "plot" "plot phase" "plot fundamental" "plot spacetime" "plot vfd" "plot across" "plot radial"; do
  $bin $sub --help 2>&1 | grep -qi usage && ok || bad "--help of $sub"
done

# Bad arguments: exit 2, the bad value named, no picture written.
expect2() {
  local text="$1"; shift
  "$bin" "$@" >"$tmp/out" 2>"$tmp/err"; local rc=$?
  if [ $rc -ne 2 ]; then bad "exit $rc (want 2) for: $* : $(cat "$tmp/err")"; return; fi
  grep -qF -- "$text" "$tmp/err" && ok || bad "error for '$*' lacks '$text': $(cat "$tmp/err")"
}
P=(plot phase --db "$db" --x volume_fraction --y pipe.aspect_ratio --facet pipe.texture)
expect2 "no_such_metric" "${P[@]}" --metric no_such_metric --out "$tmp/bad1.png"
expect2 "pipe.nonsense" plot phase --db "$db" --x pipe.nonsense --y pipe.aspect_ratio --out "$tmp/bad2.png"
expect2 "pipe.texture has 2 values" plot phase --db "$db" --x volume_fraction --y pipe.aspect_ratio --out "$tmp/bad3.png"
expect2 "deadbeef" plot spacetime --db "$db" --run deadbeef --out "$tmp/bad4.png"
expect2 "deadbeef" analyze --db "$db" --run deadbeef
expect2 "nocampaign" analyze --db "$db" --campaign nocampaign
expect2 "$tmp/none.sqlite" plot spacetime --db "$tmp/none.sqlite" --run "$run" --out "$tmp/bad5.png"
expect2 "bad6.bmp" "${P[@]}" --out "$tmp/bad6.bmp"
expect2 "volume_fraction=0.7" "${P[@]}" --where volume_fraction=0.7 --out "$tmp/bad7.png"
expect2 "1:0" "${P[@]}" --range 1:0 --out "$tmp/bad8.png"
expect2 "--labels" plot across --db "$db" --campaigns e2e-analysis --labels a,b --x pipe.texture --metric vfd --out "$tmp/bad9.png"
expect2 "no_such_metric" plot across --db "$db" --campaigns e2e-analysis --x pipe.texture --metric no_such_metric --out "$tmp/bad10.png"
expect2 "--from" plot radial --db "$db" --run "$run" --from 1.5 --out "$tmp/bad11.png"
ls "$tmp"/bad*.* >/dev/null 2>&1 && bad "a bad command wrote a file: $(ls "$tmp"/bad*)" || ok

e2e_verdict
