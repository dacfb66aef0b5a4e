#!/usr/bin/env bash
# End-to-end report test: `pipeflow report` of a tiny campaign (2 x 2 grid with
# replicates, one run then marked failed by hand with an error text) writes one HTML file that
# parses, loads nothing from the network and whose every embedded image decodes to a PNG
# (tests/e2e/check_report.py); it holds the spec, the status, the phase diagrams, the fundamental
# diagram, the error and replicate tables and the failed run's diagnosis. Bad arguments exit 2
# and write nothing.
# Usage: report_test.sh PIPEFLOW_BINARY
set -uo pipefail
bin="$1"
here="$(cd "$(dirname "$0")" && pwd)"
tmp="$(mktemp -d)"; trap 'rm -rf "$tmp"' EXIT
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"

cat >"$tmp/spec.json" <<'J'
{"name": "report-e2e", "base": {"pipe": {"length": 0.05},
  "initial": {"radial_speed": 0.2},
  "time": {"duration": 0.06, "transient": 0.02, "sample_interval": 0.002}},
 "grid": {"volume_fraction": [0.15, 0.45], "pipe.aspect_ratio": [4, 6]},
 "replicates": {"result": "mass_flux_mean", "stderr_rel": 0.001, "min": 2, "max": 3}}
J
"$bin" run "$tmp/spec.json" --db "$tmp/r.sqlite" --threads 2 >"$tmp/run.log" 2>&1 || bad "run failed: $(tail -3 "$tmp/run.log")"
# One run failed for good, with its diagnosis (as the scheduler leaves one: state, attempts, error).
python3 - "$tmp/r.sqlite" <<'P'
import sqlite3, sys
c = sqlite3.connect(sys.argv[1])
c.execute("UPDATE runs SET state = 'failed', attempts = 3, error = 'overlap ratio 0.31 exceeds 0.2 at t = 0.012 s (test)' "
          "WHERE run_id = (SELECT run_id FROM runs ORDER BY run_id LIMIT 1)")
c.commit()
P

"$bin" report --db "$tmp/r.sqlite" --out "$tmp/report.html" >"$tmp/report.log" 2>&1 && grep -q "wrote $tmp/report.html" "$tmp/report.log" &&
  ok || bad "report: $(cat "$tmp/report.log")"
# Three phase diagrams (flux, regime, the seed-to-seed error) and the fundamental diagram.
python3 "$here/check_report.py" "$tmp/report.html" 4 "report-e2e" "Status" "Spec" "<details>" "Phase diagrams" "Fundamental diagram" \
  "Runs with the largest relative error" "Runs not converged" "Replicates" "Failed runs" \
  "overlap ratio 0.31 exceeds 0.2" '&quot;stderr_rel&quot;: 0.001' >"$tmp/check.log" 2>&1 && ok || bad "check_report: $(cat "$tmp/check.log")"
[ "$(grep -c '^image' "$tmp/check.log")" -ge 4 ] && ok || bad "images: $(cat "$tmp/check.log")"
# Self-contained: one file, nothing left beside it.
[ "$(ls "$tmp" | grep -vc '^r\.sqlite\|^spec.json\|\.log$')" = "1" ] && ok || bad "files left: $(ls "$tmp")"

# plot phase on the same file: a full grid (seeds folded) draws grid cells; --cells voronoi the
# nearest-point cells; a bad --cells exits 2.
"$bin" plot phase --db "$tmp/r.sqlite" --x volume_fraction --y pipe.aspect_ratio --out "$tmp/grid.png" >"$tmp/plot.log" 2>&1 &&
  grep -q "4 runs)" "$tmp/plot.log" && ok || bad "plot phase (grid): $(cat "$tmp/plot.log")"
"$bin" plot phase --db "$tmp/r.sqlite" --x volume_fraction --y pipe.aspect_ratio --cells voronoi --boundary regime_name \
  --out "$tmp/cells.svg" >"$tmp/plot.log" 2>&1 && grep -q "nearest-point cells" "$tmp/plot.log" && grep -q "</svg>" "$tmp/cells.svg" &&
  ok || bad "plot phase --cells voronoi: $(cat "$tmp/plot.log")"
"$bin" plot phase --db "$tmp/r.sqlite" --x volume_fraction --y pipe.aspect_ratio --cells hexagons --out "$tmp/bad.png" >"$tmp/bad.log" 2>&1; rc=$?
[ $rc -eq 2 ] && grep -q "error: --cells = hexagons: expected auto, grid or voronoi" "$tmp/bad.log" && [ ! -e "$tmp/bad.png" ] && ok ||
  bad "--cells hexagons: $rc $(cat "$tmp/bad.log")"
rm -f "$tmp/grid.png" "$tmp/cells.svg"

# Bad arguments: exit 2, the option named, nothing written.
"$bin" report --db "$tmp/r.sqlite" --out "$tmp/report.png" >"$tmp/bad.log" 2>&1; rc=$?
[ $rc -eq 2 ] && grep -q "error: --out = $tmp/report.png" "$tmp/bad.log" && [ ! -e "$tmp/report.png" ] && ok || bad "--out png: $rc $(cat "$tmp/bad.log")"
"$bin" report --db "$tmp/none.sqlite" --out "$tmp/none.html" >"$tmp/bad.log" 2>&1; rc=$?
[ $rc -eq 2 ] && grep -q "error: --db = $tmp/none.sqlite: no such results database" "$tmp/bad.log" && [ ! -e "$tmp/none.html" ] &&
  [ ! -e "$tmp/none.sqlite" ] && ok || bad "missing db: $rc $(cat "$tmp/bad.log")"
"$bin" report --db "$tmp/r.sqlite" --campaign nope --out "$tmp/nope.html" >"$tmp/bad.log" 2>&1; rc=$?
[ $rc -eq 2 ] && grep -q "error: --campaign = nope" "$tmp/bad.log" && [ ! -e "$tmp/nope.html" ] && ok || bad "unknown campaign: $rc $(cat "$tmp/bad.log")"
"$bin" report --help >"$tmp/help.log" 2>&1 && grep -q "self-contained HTML" "$tmp/help.log" && ok || bad "--help: $(cat "$tmp/help.log")"

e2e_verdict
