#!/usr/bin/env bash
# Bad-input corpus: every malformed scene or campaign spec listed in cases.tsv must be refused with
# exit code 2, an "error: ..." line on stderr containing the expected fragment (which names the
# offending field path, or the line and column of a JSON syntax error), and nothing written: no
# --out folder for simulate, no --db file (nor its -journal, -wal or .lock) for plan and run, and
# no stray file in the working directory (e.g. a default results/ folder).
# `query` cases give SQL that could write to `pipeflow query --db F --sql`: F (a copy of a small
# results file made here, one done run) must keep its SHA-256 and get no non-empty -wal/-journal.
#
# Usage: tests/bad_input/run_cases.sh PIPEFLOW_BINARY [NAME_FILTER]
#   NAME_FILTER: run only the cases whose file name (or, for query, SQL) contains it.
# cases.tsv: file <TAB> command (simulate|plan|run|query|usage) <TAB> path <TAB> fragment [<TAB> extra]
#   extra: more arguments (split at spaces); for query the SQL text, passed as one --sql argument
#   (file is then "results.sqlite", the results file made here); for usage the whole command line
#   (file is then the case's name: a missing, unknown or malformed argument).
set -uo pipefail
bin="$(realpath "${1:?usage: run_cases.sh PIPEFLOW_BINARY [NAME_FILTER]}")"
filter="${2:-}"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
tmp="$(mktemp -d)"; trap 'rm -rf "$tmp"' EXIT

# An empty working directory holding links to the corpus, so that the file names in messages are
# the relative ones of cases.tsv and anything written to the working directory is noticed.
work="$tmp/work"; mkdir -p "$work"
ln -s "$here/scenes" "$work/scenes"; ln -s "$here/specs" "$work/specs"
art="$tmp/artefacts"; mkdir -p "$art"

pass=0; fail=0; n=0
failed() { fail=$((fail + 1)); echo "FAIL [$1 $2]: $3"; }

# The results file of the query cases: one tiny done run (made once, closed cleanly).
fixture="$tmp/fixture.sqlite"
make_fixture() {
  [ -f "$fixture" ] && return 0
  printf '%s\n' '{"name": "q", "base": {"pipe": {"length": 0.05, "aspect_ratio": 4},' \
    '"time": {"duration": 0.002, "transient": 0.001, "sample_interval": 0.0005}}, "grid": {"volume_fraction": [0.15]}}' \
    >"$tmp/fixture.json"
  "$bin" run "$tmp/fixture.json" --db "$fixture" --threads 1 >"$tmp/fixture.log" 2>&1 && [ ! -s "$fixture-wal" ] ||
    { echo "could not make the results file for the query cases: $(tail -3 "$tmp/fixture.log")"; return 1; }
}

while IFS=$'\t' read -r file cmd path fragment extra || [ -n "$file" ]; do
  case "$file" in ''|'#'*) continue ;; esac
  [ -n "$filter" ] && [[ "$file" != *"$filter"* ]] && { [ "$cmd" != query ] || [[ "$extra" != *"$filter"* ]]; } && continue
  n=$((n + 1))
  if [ -z "$path" ] || [[ "$fragment" != *"$path"* ]]; then
    failed "$file" "$cmd" "manifest: the fragment '$fragment' does not name the path '$path'"; continue
  fi
  out="$art/out-$n"; db="$art/db-$n.sqlite"
  read -r -a more <<<"$extra"
  sum_before=""
  case "$cmd" in
    simulate) args=(simulate "$file" --quiet --out "$out" "${more[@]}"); must_not=("$out") ;;
    plan)     args=(plan "$file" --db "$db" "${more[@]}"); must_not=("$db" "$db-journal" "$db-wal" "$db.lock") ;;
    run)      args=(run "$file" --db "$db" --threads 1 "${more[@]}"); must_not=("$db" "$db-journal" "$db-wal" "$db.lock") ;;
    query)
      make_fixture || { failed "$file" "$cmd" "no results file to query"; continue; }
      cp "$fixture" "$db"; sum_before="$(sha256sum <"$db")"
      args=(query --db "$db" --sql "$extra"); must_not=() ;;
    usage)    args=("${more[@]}"); must_not=() ;;  # a usage error: `file` names the case, extra is the command line
    *) failed "$file" "$cmd" "manifest: unknown command '$cmd'"; continue ;;
  esac
  (cd "$work" && timeout 120 "$bin" "${args[@]}" >"$tmp/stdout" 2>"$tmp/stderr"); rc=$?
  wrote=""
  for f in "${must_not[@]}"; do [ -e "$f" ] && wrote="$wrote $f"; done
  if [ -n "$sum_before" ]; then  # query: the file byte-identical, nothing waiting in a -wal or -journal
    [ "$(sha256sum <"$db")" = "$sum_before" ] || wrote="$wrote $db (its SHA-256 changed)"
    for f in "$db-wal" "$db-journal"; do [ -s "$f" ] && wrote="$wrote $f ($(stat -c %s "$f") bytes)"; done
    rm -f "$db" "$db-wal" "$db-shm" "$db-journal"
  fi
  stray="$(cd "$work" && ls -A | grep -vx -e scenes -e specs)"
  [ -n "$stray" ] && wrote="$wrote $(echo "$stray" | sed "s|^|$work/|" | tr '\n' ' ')"
  # Clean up whatever a failing case wrote, so that it does not fail the cases after it.
  rm -rf "${must_not[@]}"; (cd "$work" && ls -A | grep -vx -e scenes -e specs | xargs -r rm -rf)
  if [ $rc -ne 2 ]; then
    failed "$file" "$cmd" "exit code $rc, expected 2; stderr: $(head -c 600 "$tmp/stderr")"; continue
  fi
  # The fragment, on one line of stderr (so the path and the message belong to the same problem).
  if ! grep -qF -- "$fragment" "$tmp/stderr"; then
    failed "$file" "$cmd" "stderr lacks '$fragment'; stderr: $(head -c 600 "$tmp/stderr")"; continue
  fi
  if grep -qv '^error: ' "$tmp/stderr"; then
    failed "$file" "$cmd" "stderr has lines that are not 'error: ...': $(grep -v '^error: ' "$tmp/stderr" | head -3)"; continue
  fi
  if [ -n "$wrote" ]; then
    failed "$file" "$cmd" "wrote$wrote"; continue
  fi
  pass=$((pass + 1))
done <"$here/cases.tsv"

echo "$pass passed, $fail failed"
[ $n -gt 0 ] && [ $fail -eq 0 ]
