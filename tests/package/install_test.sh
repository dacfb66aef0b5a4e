#!/usr/bin/env bash
# `cmake --install` into a fresh prefix, then a project outside the tree built against it with
# find_package(pipeflow) (pipeflow::engine, pipeflow::db), run; the installed binary and Python
# module work from the prefix. Usage: install_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build="$1"; src="$2"
tmp="$(mktemp -d)"; trap 'rm -rf "$tmp"' EXIT
prefix="$tmp/prefix"
cmake --install "$build" --prefix "$prefix" >/dev/null
for f in bin/pipeflow include/pipeflow/engine/scene.hpp include/pipeflow/db/store.hpp \
         share/doc/pipeflow/README.md share/doc/pipeflow/docs/python.md; do
  [[ -e "$prefix/$f" ]] || { echo "FAIL: $f not installed"; exit 1; }
done
ls "$prefix"/lib*/libpipeflow_engine.a "$prefix"/lib*/cmake/pipeflow/pipeflowConfig.cmake >/dev/null
cmake -S "$src/tests/package/consumer" -B "$tmp/consumer" -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_BUILD_TYPE=Release >/dev/null
nice -n 10 cmake --build "$tmp/consumer" -j1 >/dev/null
out="$("$tmp/consumer/consumer" "$tmp/c.sqlite")"
echo "consumer: $out"
[[ "$out" == *" grains, schema 2" ]] || { echo "FAIL: consumer printed: $out"; exit 1; }
"$prefix/bin/pipeflow" --version
if [[ -d "$build/python" ]]; then
  PYTHONPATH="$prefix/lib/python3/dist-packages" /usr/bin/python3 -c \
    "import pipeflow, sys; assert pipeflow.__file__.startswith('$prefix'), pipeflow.__file__; print('python', pipeflow.__version__)"
fi
echo "ok: installed and used from $prefix"
