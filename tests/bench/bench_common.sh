# shellcheck shell=bash disable=SC2034
# Shared helpers of tests/bench/liggghts_side_by_side.sh and tests/bench/throughput.sh
# (sourced, not run).
#
# Debian packages needed: liggghts (LIGGGHTS 3.8, /usr/bin/liggghts), python3-numpy and
# python3-scipy (for tests/liggghts/make_data.py); installed with apt-get when missing.

BENCH_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
BENCH_DT=5e-7                      # time step of both codes (s), the scenes' Table I value

# Scene letter -> scene file (the same letters as scripts/liggghts_compare.sh).
scene_file() {
  case "$1" in
    A) echo "$BENCH_ROOT/campaigns/scenes/plain-D5-phi0.2.json";;
    B) echo "$BENCH_ROOT/campaigns/scenes/helix50-D5-phi0.2.json";;
    C) echo "$BENCH_ROOT/campaigns/scenes/plain-D8-phi0.4.json";;
    D) echo "$BENCH_ROOT/campaigns/scenes/helix50-D5-phi0.4.json";;  # contact-dense
    *) echo "unknown scene '$1' (expected A, B, C or D)" >&2; return 2;;
  esac
}

# Installs the Debian packages if missing; sets PY to a python3 with numpy and scipy.
ensure_deps() {
  local SUDO="" need=()
  [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  command -v liggghts >/dev/null || need+=(liggghts)
  PY=""
  for p in python3 /usr/bin/python3; do
    if "$p" -c "import numpy, scipy" 2>/dev/null; then PY="$p"; break; fi
  done
  [[ -n "$PY" ]] || need+=(python3-numpy python3-scipy)
  source "$BENCH_ROOT/scripts/ensure_packages.sh"
  ((${#need[@]} == 0)) || ensure_packages "${need[@]}"
  if [[ -z "$PY" ]]; then
    /usr/bin/python3 -c "import numpy, scipy" || { echo "numpy/scipy still missing" >&2; return 1; }
    PY=/usr/bin/python3
  fi
}

# Median of the numbers given as arguments.
median() { printf '%s\n' "$@" | sort -g | awk '{a[NR]=$1} END{if(NR%2) print a[(NR+1)/2]; else print (a[NR/2]+a[NR/2+1])/2}'; }

# Value of a top-level numeric key of a JSON file (summary.json is flat).
json_num() { "$PY" -c "import json,sys; print(json.load(open(sys.argv[1]))[sys.argv[2]])" "$1" "$2"; }
