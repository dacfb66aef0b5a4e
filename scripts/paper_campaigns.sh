#!/usr/bin/env bash
# Runs every reproduction campaign of campaigns/paper/ into one database (docs/reproduction.md).
# Resumable: run it again after a kill or Ctrl-C and it continues where it stopped (done runs are
# kept, interrupted ones resume from their last checkpoint). Then scripts/paper_figures.sh DB.
#
# Usage: scripts/paper_campaigns.sh DB [--threads N] [--only PATTERN]
#   --threads N      engines in parallel (default: the machine's cores)
#   --only PATTERN   only the campaign files whose name matches the shell pattern (e.g. 'seg-*')
# Wall time of the figure campaigns and of the segregation search (seg-*) on 2 cores: measured in
# docs/reproduction.md.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
PF="${PIPEFLOW:-$ROOT/build/pipeflow}"
[[ "${1:-}" == "-h" || "${1:-}" == "--help" || $# -lt 1 ]] && { sed -n '2,11p' "$0"; exit $(( $# < 1 ? 2 : 0 )); }
DB="$1"; shift
threads="$(nproc 2>/dev/null || echo 2)" only="*"
while [[ $# -gt 0 ]]; do
  case "$1" in
    --threads) threads="$2"; shift 2 ;;
    --only) only="$2"; shift 2 ;;
    *) echo "paper_campaigns.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
[[ -x "$PF" ]] || { echo "paper_campaigns.sh: no pipeflow binary at $PF (build first: scripts/test.sh or cmake --build build)" >&2; exit 2; }
rc=0
for spec in "$ROOT"/campaigns/paper/*.json; do
  name="$(basename "$spec" .json)"
  # shellcheck disable=SC2053
  [[ "$name" == $only ]] || continue
  echo "== $name ($(date -u +%H:%M:%S))"
  # `run` on a file that already holds the campaign continues it (the same spec resumes).
  "$PF" run "$spec" --db "$DB" --threads "$threads" || { rc=$?; echo "paper_campaigns.sh: $name ended with exit $rc" >&2; }
done
echo "paper_campaigns.sh: done; figures: scripts/paper_figures.sh $DB"
exit $rc
