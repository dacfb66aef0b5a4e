#!/usr/bin/env bash
# Shared set-up for demo.sh and test.sh: install missing Debian packages, then build Release.
# Usage: source scripts/setup.sh   (sets PIPEFLOW_ROOT and PIPEFLOW_BUILD)
set -euo pipefail
PIPEFLOW_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
PIPEFLOW_BUILD="${PIPEFLOW_BUILD:-$PIPEFLOW_ROOT/build}"

# Debian packages the build and the tests need (by name; nothing is downloaded at build time).
PIPEFLOW_PACKAGES=(g++ cmake make libeigen3-dev libtbb-dev nlohmann-json3-dev libsqlite3-dev
                   libgtest-dev libgmock-dev libcli11-dev libbenchmark-dev libssl-dev python3)

missing=()
for p in "${PIPEFLOW_PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "pipeflow: installing missing Debian packages: ${missing[*]}"
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${missing[@]}"
fi

jobs="$(nproc 2>/dev/null || echo 2)"
cmake -S "$PIPEFLOW_ROOT" -B "$PIPEFLOW_BUILD" -DCMAKE_BUILD_TYPE=Release ${PIPEFLOW_CMAKE_ARGS:-} >/dev/null
cmake --build "$PIPEFLOW_BUILD" -j "$jobs"
