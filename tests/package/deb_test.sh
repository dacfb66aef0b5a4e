#!/usr/bin/env bash
# `cpack -G DEB`, then the package installed with dpkg -i: the installed `pipeflow --version`, a
# short `simulate` and `import pipeflow` work, `pipeflow slurm` names the installed binary, and the package's dependencies are Debian package
# names dpkg knows. Changes the machine, so: root only (exit 77 otherwise, or when a pipeflow
# package is installed already), and dpkg -r restores it whatever happens.
# Usage: deb_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build="$1"; src="$2"
[[ "$(id -u)" == 0 ]] || { echo "skipped: needs root (dpkg -i)"; exit 77; }
command -v dpkg-shlibdeps >/dev/null || { echo "skipped: dpkg-shlibdeps missing (dpkg-dev)"; exit 77; }
if dpkg-query -W -f='${Status}' pipeflow 2>/dev/null | grep -q "install ok installed"; then
  echo "skipped: a pipeflow package is installed already; not replacing it"; exit 77
fi
tmp="$(mktemp -d)"
cleanup() {
  dpkg -r pipeflow >/dev/null 2>&1 || true
  rm -rf "$tmp"
}
trap cleanup EXIT
(cd "$tmp" && cpack -G DEB --config "$build/CPackConfig.cmake" -B "$tmp" >/dev/null)
deb="$(ls "$tmp"/pipeflow_*.deb)"
depends="$(dpkg-deb -f "$deb" Depends)"
echo "Depends: $depends"
for name in $(echo "$depends" | tr ',' '\n' | sed 's/(.*)//; s/|.*//' | tr -d ' '); do
  apt-cache show "$name" >/dev/null 2>&1 || { echo "FAIL: dependency $name is not a Debian package"; exit 1; }
done
spec="$src/campaigns/quickstart.json"
# `slurm` from the build tree names itself while nothing is installed, the installed binary after.
"$build/pipeflow" slurm "$spec" --shards 2 | grep -qxF "bin='$(realpath "$build/pipeflow")'" \
  || { echo "FAIL: slurm does not name the build's binary before the install"; exit 1; }
dpkg -i "$deb" >/dev/null
"$build/pipeflow" slurm "$spec" --shards 2 | grep -qxF "bin='/usr/bin/pipeflow'" \
  || { echo "FAIL: slurm does not name the installed binary"; exit 1; }
[[ "$(command -v pipeflow)" == /usr/bin/pipeflow ]] || { echo "FAIL: pipeflow not on PATH at /usr/bin"; exit 1; }
[[ "$(/usr/bin/pipeflow --version)" == "pipeflow "* ]]
/usr/bin/pipeflow simulate /usr/share/pipeflow/campaigns/scenes/quickstart.json --set time.duration=0.005 \
  --set time.transient=0 --quiet --json > "$tmp/summary.json"
grep -q '"stop_reason": "duration"' "$tmp/summary.json"
(cd "$tmp" && env -u PYTHONPATH /usr/bin/python3 -c "
import pipeflow
assert pipeflow.__file__.startswith('/usr/lib/python3/dist-packages/'), pipeflow.__file__
r = pipeflow.simulate({'pipe': {'length': 0.05, 'aspect_ratio': 4}, 'time': {'dt': 'auto', 'duration': 0.005}})
print('import pipeflow: ok,', pipeflow.__version__, r['summary']['particles'], 'grains')")
echo "ok: $(basename "$deb") installs and runs; removed again"
