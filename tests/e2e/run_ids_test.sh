#!/usr/bin/env bash
# Run ids of the shipped campaigns are those computed before the scene had an "output" block: a
# new scene key at its default must leave the canonical scene, hence every id, as it was.
# tests/e2e/run_ids/<spec>.txt holds the ids of the code at a4842ad (sorted).
# Usage: run_ids_test.sh PIPEFLOW_BINARY SOURCE_DIR
set -euo pipefail
bin="$1"; src="$2"
tmp="$(mktemp -d)"; trap 'rm -rf "$tmp"' EXIT
status=0
for expected in "$src"/tests/e2e/run_ids/*.txt; do
  name="$(basename "$expected" .txt)"
  spec="$(find "$src/campaigns" -name "$name.json" -not -path "*/scenes/*" | head -1)"
  # --max-runs 0: register the campaign's runs, run none.
  "$bin" run "$spec" --db "$tmp/$name.sqlite" --max-runs 0 --threads 1 2>/dev/null
  "$bin" query --db "$tmp/$name.sqlite" --sql "SELECT run_id FROM runs ORDER BY run_id" --format csv | tail -n +2 \
    > "$tmp/$name.ids"
  if ! diff -q "$expected" "$tmp/$name.ids" >/dev/null; then
    echo "FAIL: $name: run ids differ from the ones before the output block:"; diff "$expected" "$tmp/$name.ids" | head -5
    status=1
  else
    echo "ok: $name: $(wc -l < "$expected") run ids unchanged"
  fi
done
exit "$status"
