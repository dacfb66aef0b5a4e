#!/usr/bin/env bash
# The reproduction's number script on the paper-scale segregation campaigns, shortened:
# seg-paper-pipe, its layering controls and seg-fig6-map with the pipe cut to 5 cm, 0.12 s and
# fewer points (the real campaigns are far too long for CI), run into one file; then
# scripts/paper_numbers.py, whose tables must be there with numbers in them: every done mixture run
# has its excess segregation E_r (so each was matched with both of its single-species controls),
# the criterion's verdict lines for claims 5 and 6 and the Fig. 6 map's grids and its check
# against campaign (a) are printed; then scripts/paper_figures.sh draws these figures from the
# same file.
# Needs /usr/bin/python3 with python3-numpy and python3-scipy (scripts/setup.sh installs them).
# Usage: paper_scripts_test.sh PIPEFLOW_BINARY
set -uo pipefail
bin="$1"
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
py=/usr/bin/python3
"$py" - "$root/campaigns/paper" "$tmp" <<'P' || { echo "could not write the short specs"; exit 1; }
import json, sys
src, out = sys.argv[1:]
for name in ("seg-paper-pipe", "seg-paper-pipe-layering", "seg-fig6-map"):
    s = json.load(open(f"{src}/{name}.json"))
    s["base"]["pipe"]["length"] = 0.05
    s["base"]["time"].update({"duration": 0.12, "transient": 0.04})
    if name == "seg-fig6-map":
        s["grid"].update({"volume_fraction": [0.2, 0.3], "pipe.aspect_ratio": [5, 6]})
        s["grid"]["pipe.texture"] = [t for t in s["grid"]["pipe.texture"] if t.get("pitch", 0.05) == 0.05]
    else:
        s["grid"]["initial.seed"] = s["grid"]["initial.seed"][:2]
    json.dump(s, open(f"{out}/{name}.json", "w"))
P
for n in seg-paper-pipe-layering seg-paper-pipe seg-fig6-map; do
  "$bin" run "$tmp/$n.json" --db "$tmp/t.sqlite" --threads 2 >"$tmp/run.log" 2>&1 && ok || bad "run $n: $(tail -2 "$tmp/run.log")"
done
"$py" "$root/scripts/paper_numbers.py" "$tmp/t.sqlite" >"$tmp/numbers.md" 2>"$tmp/err.txt" && ok \
  || bad "paper_numbers.py exited non-zero: $(tail -3 "$tmp/err.txt")"
for heading in "Segregation at the paper's scale" "Fig. 6 at size ratio 2" "Criterion (reproduction.md" \
               "claim 5, 50 mm helix of 2.4 mm grains against the plain pipe, E_r" "claim 6, 50 mm against 10 mm helix" \
               "Benjamini–Hochberg discoveries at 5 %" "At (φ, D/d) = (0.2, 5)" "Noise: one snapshot of a random mixture"; do
  grep -qF "$heading" "$tmp/numbers.md" && ok || bad "no line with: $heading"
done
# Every done run of the paper-scale table: 12 columns, E_r (column 8 of the row) a number ± its error.
rows="$(sed -n "/^### Segregation at the paper's scale/,/^Growth tests/p" "$tmp/numbers.md" | grep '| done |')"
[ "$(printf '%s\n' "$rows" | grep -c .)" -eq 8 ] && ok || bad "expected 8 done mixture runs in the table, got: $rows"
printf '%s\n' "$rows" | awk -F'|' '{ if ($8 !~ /^ [-+]?[0-9.]+ ± [0-9.]+ $/) { print "E_r not a number: " $0; bad = 1 } } END { exit bad }' \
  && ok || bad "a mixture run without its excess segregation"
# The map: 3 walls would be 12 points; the short map has 2 walls x 2 x 2 = 8, each pooled over 2 seeds.
grep -qE '^\| 5 \| [0-9.]+ ± [0-9.]+( ★)? \| [0-9.]+ ± [0-9.]+( ★)? \|$' "$tmp/numbers.md" && ok || bad "the map has no numeric D/d = 5 row"
# The figure script on the same file: the paper-scale segregation figures it draws (and it ends in the numbers).
PIPEFLOW="$bin" bash "$root/scripts/paper_figures.sh" "$tmp/t.sqlite" "$tmp/figs" >"$tmp/figs.log" 2>&1 && ok \
  || bad "paper_figures.sh exited non-zero: $(grep -v '^|' "$tmp/figs.log" | tail -3)"
for png in seg-paper-vfd-plain seg-paper-radial-plain seg-paper-radial-helix50-small seg-paper-spacetime-helix50-small \
           seg-paper-radial-helix50-large fig6-vfd-over-floor fig6-core-share; do
  head -c 8 "$tmp/figs/$png.png" 2>/dev/null | od -An -c | grep -q 'P   N   G' && ok || bad "no figure $png.png"
done
cmp -s "$tmp/numbers.md" "$tmp/figs/numbers.md" && ok || bad "paper_figures.sh's numbers.md differs from paper_numbers.py's"
e2e_verdict
