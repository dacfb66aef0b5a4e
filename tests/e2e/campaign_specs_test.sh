#!/usr/bin/env bash
# Every campaign spec the repository ships (campaigns/*.json, campaigns/paper/*.json) passes
# `pipeflow plan`: its keys, grid and every run's physics are valid, so a campaign that takes hours
# cannot stop on a typo at its first run. The campaigns themselves are not run here (nor probed:
# --no-probe). `plan` is given
# a database path in a temp folder that does not exist: it must neither fail on it nor create it.
# Usage: campaign_specs_test.sh PIPEFLOW_BINARY
set -uo pipefail
bin="$1"
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
n=0
for spec in "$root"/campaigns/*.json "$root"/campaigns/paper/*.json; do
  n=$((n + 1))
  name="$(basename "$spec")"
  if "$bin" plan "$spec" --db "$tmp/none.sqlite" --no-probe >"$tmp/plan.txt" 2>&1 && grep -q "runs" "$tmp/plan.txt"; then ok
  else bad "$name: plan exited non-zero or said nothing: $(head -3 "$tmp/plan.txt")"; fi
  [ ! -e "$tmp/none.sqlite" ] && ok || bad "$name: plan created its database"
done
[ "$n" -ge 10 ] && ok || bad "found only $n specs under $root/campaigns"
e2e_verdict "($n specs)"
