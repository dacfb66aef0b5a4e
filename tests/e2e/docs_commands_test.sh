#!/usr/bin/env bash
# The commands the README and the tutorial show run as written. Every fenced block tagged `sh` in
# README.md and docs/tutorial.md is run, block after block in the order of the page, by bash -e in a
# folder laid out like a checkout (campaigns/, scripts/, docs/ linked from the repository, build/
# linked to the folder of the binary under test; results/ and out/ are the folder's own), so that a
# renamed option, a moved file or a scene that stopped being valid fails here. Blocks tagged
# `console` are shown, not run: the two set-up commands. Of those, scripts/test.sh is what CI runs;
# scripts/demo.sh is run here at the end, in the repository itself (it builds into the binary's
# folder, which must then be a Release build as demo.sh makes, and writes results/quickstart*,
# which git ignores), and its closing lines must name the files the README says it leaves.
# Usage: docs_commands_test.sh PIPEFLOW_BINARY
set -uo pipefail
bin="$(realpath "$1")"
build="$(dirname "$bin")"
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
work="$tmp/checkout"
mkdir -p "$work"
for d in campaigns scripts docs; do ln -s "$root/$d" "$work/$d"; done
ln -s "$build" "$work/build"

# blocks FILE: writes the file's `sh` blocks to $tmp/blocks/NAME-K.sh, prints their count.
blocks() {
  local name out
  name="$(basename "$1" .md)"
  out="$tmp/blocks"
  mkdir -p "$out"
  awk -v out="$out/$name" '
    /^```sh[[:space:]]*$/ { inside = 1; k++; file = sprintf("%s-%02d.sh", out, k); printf "" > file; next }
    /^```/ && inside     { inside = 0; close(file); next }
    inside               { print >> file }
    END                  { print k + 0 }' "$1"
}
for page in README.md docs/tutorial.md; do
  n="$(blocks "$root/$page")"
  [ "$n" -ge 1 ] && ok || bad "$page has no sh block"
  for f in "$tmp/blocks/$(basename "$page" .md)"-*.sh; do
    [ -e "$f" ] || continue
    if (cd "$work" && bash -e -o pipefail "$f" >"$tmp/out.txt" 2>&1); then ok
    else bad "$page, block $(basename "$f" .sh): $(tail -5 "$tmp/out.txt")"; echo "--- the block:"; cat "$f"; fi
  done
done
# The tutorial's promises: the refined campaign has runs beyond the grid, the figures are there.
grep -q "refine_round 1" <(cd "$work" && "$bin" status --db results/tutorial.sqlite) && ok || bad "tutorial: no refined runs"
for png in tutorial-regime tutorial-flux tutorial-spacetime; do
  [ -s "$work/results/$png.png" ] && ok || bad "tutorial: no results/$png.png"
done
[ -s "$work/results/tutorial-report.html" ] && ok || bad "tutorial: no report"

if grep -q "^CMAKE_BUILD_TYPE:STRING=Release$" "$build/CMakeCache.txt" 2>/dev/null; then
  if PIPEFLOW_BUILD="$build" bash "$root/scripts/demo.sh" >"$tmp/demo.txt" 2>&1; then ok
  else bad "scripts/demo.sh: $(tail -5 "$tmp/demo.txt")"; fi
  for f in results/quickstart.sqlite results/quickstart-phase.png results/quickstart-report.html; do
    grep -qF "$root/$f" "$tmp/demo.txt" && [ -s "$root/$f" ] && ok || bad "demo.sh did not leave $f"
  done
else
  echo "not a Release build ($build): scripts/demo.sh not run"
fi
e2e_verdict
