#!/usr/bin/env bash
# Fuzz the scene and campaign parsers/validators (tests/fuzz/spec_fuzzer.cpp, docs/bad-input.md).
#   scripts/fuzz.sh [SECONDS]     default 60 s of fuzzing
# Installs missing Debian packages (clang, libFuzzer, the project's build dependencies), configures
# a separate build folder with clang++ and -DPIPEFLOW_FUZZ=ON, builds spec_fuzzer, replays the seed
# corpus (tests/fuzz/corpus), then fuzzes for SECONDS on one process and reports what it found.
# Environment:
#   PIPEFLOW_FUZZ_BUILD  build folder (default build-fuzz/); the grown corpus is kept in
#                        BUILD/fuzz-corpus, crashes/timeouts/OOMs in BUILD/fuzz-artifacts
#   JOBS                 parallel build jobs (default 2)
#   FUZZ_ARGS            extra libFuzzer flags, e.g. "-seed=1"
#   PIPEFLOW_FUZZ_MAX_RUNS  largest grid given to campaign_from_json (default 2000; see the fuzzer)
# Exit status: 0 if nothing was found, 1 if the fuzzer reported a crash, timeout, OOM or leak.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
seconds="${1:-60}"
build="${PIPEFLOW_FUZZ_BUILD:-$root/build-fuzz}"
jobs="${JOBS:-2}"

# clang 14 is Debian 12's default; its libFuzzer runtime (libclang_rt.fuzzer) is in
# libclang-rt-14-dev. The rest is what configuring the project needs.
packages=(clang libclang-rt-14-dev cmake make libeigen3-dev libtbb-dev nlohmann-json3-dev
          libsqlite3-dev libcli11-dev libssl-dev)
source "$(dirname "${BASH_SOURCE[0]}")/ensure_packages.sh"
ensure_packages "${packages[@]}"

cmake -S "$root" -B "$build" -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
      -DPIPEFLOW_FUZZ=ON -DPIPEFLOW_BUILD_TESTS=OFF -DPIPEFLOW_BUILD_BENCH=OFF >/dev/null
cmake --build "$build" -j "$jobs" --target spec_fuzzer
fuzzer="$build/spec_fuzzer"

seeds="$root/tests/fuzz/corpus"
corpus="$build/fuzz-corpus"
artifacts="$build/fuzz-artifacts"
mkdir -p "$corpus" "$artifacts"
log="$build/fuzz-$(date +%Y%m%d-%H%M%S).log"
before="$(ls "$artifacts" | wc -l)"

# Bounded: one process, inputs of at most 4 kB, 10 s per input, 2 GB of memory.
flags=(-max_len=4096 -timeout=10 -rss_limit_mb=2048 -dict="$root/tests/fuzz/spec.dict"
       -artifact_prefix="$artifacts/" -print_final_stats=1)

echo "fuzz: replaying the seed corpus ($(ls "$seeds" | wc -l) inputs)"
"$fuzzer" "${flags[@]}" -runs=0 "$seeds" >"$log.replay" 2>&1 || {
  echo "fuzz: a seed input fails; see $log.replay"; tail -40 "$log.replay"; exit 1; }

echo "fuzz: fuzzing for $seconds s (log: $log)"
rc=0
# shellcheck disable=SC2086
"$fuzzer" "${flags[@]}" -max_total_time="$seconds" ${FUZZ_ARGS:-} "$corpus" "$seeds" >"$log" 2>&1 || rc=$?

execs="$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' | tail -1)"
speed="$(grep -o 'stat::average_exec_per_sec: *[0-9]*' "$log" | grep -o '[0-9]*$' | tail -1)"
cov="$(grep -o 'cov: [0-9]*' "$log" | tail -1)"
echo "fuzz: ${execs:-?} executions in $seconds s (${speed:-?} exec/s), ${cov:-cov: ?} edges," \
     "corpus $(ls "$corpus" | wc -l) inputs"
after="$(ls "$artifacts" | wc -l)"
if [ "$rc" -ne 0 ] || [ "$after" -gt "$before" ]; then
  echo "fuzz: FOUND something (exit code $rc); new artifacts in $artifacts:"
  ls -t "$artifacts" | head -$((after - before + 1))
  grep -E "ERROR: |SUMMARY: |runtime error|property violated|deadly signal|Timeout|out-of-memory" "$log" | head -20
  echo "fuzz: reproduce with: $fuzzer ARTIFACT"
  exit 1
fi
echo "fuzz: nothing found"
