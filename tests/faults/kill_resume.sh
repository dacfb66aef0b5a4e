#!/usr/bin/env bash
# SIGKILL/resume stress test: a campaign killed KILLS times at random moments (and, with gdb, at
# exact points inside checkpoint writes and result commits), resumed each time, must end
# bit-identical to an uninterrupted run. See docs/faults.md.
# Usage: kill_resume.sh PIPEFLOW_BIN [KILLS] [--targeted N] [--seed S] [--keep DIR]
exec python3 "$(dirname "${BASH_SOURCE[0]}")/kill_resume.py" "$@"
