#!/usr/bin/env bash
# Set up (missing Debian packages, Release build), then run the quick-start campaign
# (campaigns/quickstart.json: 8 short runs over volume fraction x texture, dt auto) into
# results/quickstart.sqlite, print a few key columns of their table, draw the phase diagram
# (results/quickstart-phase.png), write the campaign's report (results/quickstart-report.html: one
# self-contained HTML file) and print where the database, the figure and the report are.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/setup.sh"
cd "$PIPEFLOW_ROOT"
bin="$PIPEFLOW_BUILD/pipeflow"
db="$PIPEFLOW_ROOT/results/quickstart.sqlite"
"$bin" plan campaigns/quickstart.json --db "$db"
echo
# run skips what an earlier demo already finished; Ctrl-C checkpoints, `pipeflow resume` continues.
"$bin" run campaigns/quickstart.json --db "$db"
echo
# A few columns a person reads at a glance; `query` without --columns prints every stored result.
"$bin" query --db "$db" --campaign quickstart \
  --columns pipe.texture,volume_fraction,state,mass_flux_mean,mass_flux_stderr,regime_name,wave_speed
echo
fig="$PIPEFLOW_ROOT/results/quickstart-phase.png"
"$bin" plot phase --db "$db" --campaign quickstart --x volume_fraction --y pipe.texture \
  --metric mass_flux_mean --out "$fig"
echo
report="$PIPEFLOW_ROOT/results/quickstart-report.html"
"$bin" report --db "$db" --campaign quickstart --out "$report"
echo
echo "Database: $db"
echo "Figure:   $fig  (mass flux over volume fraction x texture; more in docs/analysis.md)"
echo "Report:   $report  (spec, status, figures, errors; open it in a browser, no network needed)"
echo "  e.g.  sqlite3 $db 'SELECT * FROM campaign_status'"
echo "        $bin query --db $db --format csv      # every column: grid values and all stored results"
