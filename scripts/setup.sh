#!/usr/bin/env bash
# Shared set-up for demo.sh and test.sh: install missing Debian packages, then build Release.
# Usage: source scripts/setup.sh   (sets PIPEFLOW_ROOT and PIPEFLOW_BUILD)
set -euo pipefail
PIPEFLOW_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
PIPEFLOW_BUILD="${PIPEFLOW_BUILD:-$PIPEFLOW_ROOT/build}"

# Debian packages the build and the tests need (by name; nothing is downloaded at build time).
PIPEFLOW_PACKAGES=(g++ cmake make libeigen3-dev libtbb-dev nlohmann-json3-dev libsqlite3-dev
                   libgtest-dev libgmock-dev libcli11-dev libbenchmark-dev libssl-dev python3
                   pkg-config libcairo2-dev fonts-dejavu-core
                   python3-numpy python3-scipy sqlite3  # the paper scripts, the tutorial, their tests
                   pybind11-dev python3-pandas python3-pytest python3-matplotlib  # the Python module, its tests, its example
                   python3-vtk9 paraview        # reading the ParaView snapshots back in their tests (pvpython: the .pvd)
                   dpkg-dev                     # cpack -G DEB (dpkg-shlibdeps) and its test
                   gdb                          # the targeted kills of faults_kill_targeted (else skipped)
                   openmpi-bin libopenmpi-dev   # MPI: optional for the build (run --mpi), used by e2e_mpi
                   slurm-wlm munge)             # the one-node Slurm that e2e_slurm starts (skipped without root)

source "$(dirname "${BASH_SOURCE[0]}")/ensure_packages.sh"
ensure_packages "${PIPEFLOW_PACKAGES[@]}"

jobs="$(nproc 2>/dev/null || echo 2)"
cmake -S "$PIPEFLOW_ROOT" -B "$PIPEFLOW_BUILD" -DCMAKE_BUILD_TYPE=Release ${PIPEFLOW_CMAKE_ARGS:-} >/dev/null
cmake --build "$PIPEFLOW_BUILD" -j "$jobs"
