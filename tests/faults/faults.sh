#!/usr/bin/env bash
# Fault scenarios: disk full, read-only results file, two runners on one database, corrupted
# checkpoints. See docs/faults.md.
# Usage: faults.sh PIPEFLOW_BIN [disk-full|read-only|two-runners|corrupt-checkpoint ...]
exec python3 "$(dirname "${BASH_SOURCE[0]}")/faults.py" "$@"
