#!/usr/bin/env bash
# ensure_packages PKG...: installs with apt-get the Debian packages of the list that are missing
# (by name; nothing else is downloaded). Sourced by setup.sh, fuzz.sh and the benchmark scripts.
ensure_packages() {
  local missing=() p
  for p in "$@"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  ((${#missing[@]})) || return 0
  echo "pipeflow: installing missing Debian packages: ${missing[*]}" >&2
  local sudo=""; [ "$(id -u)" -ne 0 ] && sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq "${missing[@]}"
}
