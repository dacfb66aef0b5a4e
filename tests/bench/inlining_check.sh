#!/usr/bin/env bash
# Checks that the step's per-instruction-set clones call no Eigen function out of line.
#
# Usage: tests/bench/inlining_check.sh BINARY [REGEX]
#   BINARY  a pipeflow binary or any executable that links pipeflow_engine (e.g. build/pipeflow)
#   REGEX   which functions to check, an extended regex on their demangled names; the default
#           takes every clone of engine/isa_dispatch.hpp (IsaClone<W>::run, run_flat: the step loops,
#           the chunks' force loops, the contact flushes, the kick/drift passes) and, for binaries
#           built before it, the hand-written clones advance_*, force_chunk_*, flush_*
# Every contact goes through these loops, so one of Eigen's assignment loops left out of line in
# them is a call per contact (docs/history/performance-log.md, "The neighbour build on threads").
# GCC's choice moves with unrelated changes in the same translation unit, hence this check after
# a change that touches the engine's step.
# Exits 0 when none of the checked functions calls Eigen; 1 naming each function and call found,
# or when no function matches REGEX (a renamed clone would otherwise pass unchecked); 2 on bad
# arguments. Needs objdump (binutils).
set -euo pipefail

case "${1:-}" in
  -h|--help) sed -n '2,16p' "$0"; exit 0;;
  "") echo "inlining_check: expected a binary (see --help)" >&2; exit 2;;
esac
bin="$1"
default_regex='IsaClone<|::(advance|force_chunk|flush)_(scalar|sse2|avx2|avx512)[<(]'
regex="${2:-$default_regex}"
[[ -x "$bin" ]] || { echo "inlining_check: no executable at $bin" >&2; exit 2; }
command -v objdump >/dev/null || { echo "inlining_check: objdump not found (apt-get install binutils)" >&2; exit 2; }

# Function headers are "ADDRESS <NAME>:"; a call is "... call ADDRESS <TARGET>" (jmp: a tail call),
# an Eigen function's TARGET "Eigen::..." after its return type, if any.
objdump -d -C --no-show-raw-insn "$bin" | awk -v re="$regex" '
  /^[0-9a-f]+ <.*>:$/ {
    name = $0; sub(/^[0-9a-f]+ </, "", name); sub(/>:$/, "", name)
    checking = name ~ re
    if (checking) ++functions
    next
  }
  checking && /\t(call|jmp)[a-z]* +[0-9a-f]+ <([A-Za-z_:]+ )?Eigen::/ {
    target = $0; sub(/^.*\t(call|jmp)[a-z]* +/, "", target)
    print "out-of-line Eigen call in " name ": " target
    ++calls
  }
  END {
    if (functions == 0) { print "inlining_check: no function matches /" re "/" > "/dev/stderr"; exit 1 }
    if (calls > 0) { print calls " out-of-line Eigen call(s) in the " functions " checked functions" > "/dev/stderr"; exit 1 }
    print "inlining_check: " functions " functions checked, no out-of-line Eigen call"
  }'
