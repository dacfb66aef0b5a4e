#!/usr/bin/env bash
# The same campaign on 1, 2 and 3 threads, and in pieces with Ctrl-C, SIGKILL and resumes on
# changing thread counts, gives bit-identical results, series and maps. See docs/faults.md.
# Usage: threads_repro.sh PIPEFLOW_BIN [SEEDS]
exec python3 "$(dirname "${BASH_SOURCE[0]}")/threads_repro.py" "$@"
