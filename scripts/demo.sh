#!/usr/bin/env bash
# Set up (missing Debian packages, Release build), then run the quick-start scene and print
# where its results are. Until campaigns exist, the demo is one short scene.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/setup.sh"
out="$PIPEFLOW_ROOT/results/quickstart"
echo "pipeflow: running campaigns/scenes/quickstart.json (binary, helix, 0.05 s simulated)"
"$PIPEFLOW_BUILD/pipeflow" simulate "$PIPEFLOW_ROOT/campaigns/scenes/quickstart.json" --out "$out"
echo
echo "Results:  $out  (timeseries.csv, density_s0.csv, density_s1.csv, summary.json; docs/output.md)"
