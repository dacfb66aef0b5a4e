#!/usr/bin/env bash
# Sanitizer builds (docs/faults.md). Each mode configures its own build folder, builds, runs and
# prints how long the build and the run took.
#   scripts/sanitize.sh address [CTEST ARGS]   ASan + UBSan (-DPIPEFLOW_SANITIZE=address,undefined)
#                                              in build-asan; ctest -L "unit|validation", e2e_mpi
#                                              without leak checks, then the campaign, cluster,
#                                              refine, replicates and report e2e scripts without a
#                                              timeout (SANITIZE_QUICK=1: ctest -L unit only,
#                                              without e2e_mpi; what .ci/run runs)
#   scripts/sanitize.sh thread                 TSan (-DPIPEFLOW_SANITIZE=thread) in build-tsan; the
#                                              scheduler end to end: tests/e2e/campaign_test.sh, a
#                                              one-run simulate --threads 3 (threads inside a run), a
#                                              2-thread campaign with frequent checkpoints, Ctrl-C,
#                                              resume and status/query while it runs, and the
#                                              engine's Neighbors and Threads tests (the blocked
#                                              neighbour build, whole threaded runs)
# Environment: PIPEFLOW_SANITIZE_BUILD (build folder), JOBS (parallel jobs, default: cores).
# Exit status 0 only if the build succeeded and nothing was reported.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
mode="${1:-address}"
[ $# -gt 0 ] && shift
jobs="${JOBS:-$(nproc 2>/dev/null || echo 2)}"
case "$mode" in
  address|asan) build="${PIPEFLOW_SANITIZE_BUILD:-$root/build-asan}"; sanitizers=address,undefined ;;
  thread|tsan)  build="${PIPEFLOW_SANITIZE_BUILD:-$root/build-tsan}"; sanitizers=thread ;;
  *) echo "usage: $0 address|thread [ctest arguments]" >&2; exit 2 ;;
esac

t0=$(date +%s)
# -O1 -g1 (line tables: ASan's reports still name file and line): the instrumented build compiles
# several times faster than at RelWithDebInfo's -O2 -g, and the build is most of the quick pass's
# time. The executables (CLI, test programs) at -O0: a test's time is spent in the libraries, which
# stay at -O1, and the CLI and test files are two thirds of the instrumented compile. Measured:
# docs/history/ci-log.md, docs/faults.md "Sanitizers".
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DPIPEFLOW_SANITIZE="$sanitizers" \
      -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" -DPIPEFLOW_EXECUTABLE_FLAGS=-O0 \
      -DPIPEFLOW_BUILD_BENCH=OFF >/dev/null
if [ "$sanitizers" = thread ]; then
  cmake --build "$build" -j "$jobs" --target pipeflow engine_unit_tests
elif [ "${SANITIZE_QUICK:-0}" != 0 ]; then
  cmake --build "$build" -j "$jobs" --target pipeflow_quick_tests  # what ctest -L unit runs
else
  cmake --build "$build" -j "$jobs"
fi
t1=$(date +%s)
echo "sanitize $mode: build took $((t1 - t0)) s ($build)"

if [ "$sanitizers" = address,undefined ]; then
  # Leaks and init order on; the first ASan or UBSan finding aborts the program, so the test fails.
  # (detect_stack_use_after_return=1 finds more but makes the runs markedly slower again.)
  export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:check_initialization_order=1:strict_init_order=1:abort_on_error=1}"
  export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
  # fontconfig's process-lifetime cache (cairo text in the figures) is not ours: tests/faults/lsan.supp.
  export LSAN_OPTIONS="${LSAN_OPTIONS:-suppressions=$root/tests/faults/lsan.supp}"
  rc=0
  # The campaign end-to-end tests run slower instrumented than their ctest timeouts allow, and
  # e2e_refine times its kills for the Release binary (under ASan they all landed before the
  # refinement rounds): they run afterwards, one at a time, without a timeout (not in the quick
  # pass). e2e_replicates and e2e_report are campaigns end to end too, and were most of the quick
  # pass's test time; they run afterwards like the others (measured: docs/history/ci-log.md).
  # The quick pass (CI) runs the unit label only: the validation binary (Chung & Ooi, the pipe
  # validations: a large share of the tests' time and of the build) runs the engine paths the unit
  # tests run, at longer lengths; the full run has it.
  # Not here either, for what they test is not memory: the poison runs and the real Slurm (whole
  # campaigns through crash handlers and daemons; under ASan the sanitizer's own SIGSEGV handler
  # stands in front of pipeflow's), the install and the .deb (cpack builds every target of this
  # instrumented tree) and the Python module (an instrumented library in an uninstrumented
  # interpreter). The Release suite runs them all.
  labels="unit|validation"
  [ "${SANITIZE_QUICK:-0}" != 0 ] && labels="unit"
  ctest --test-dir "$build" -L "$labels" \
    -E "^(e2e_(campaign|cluster|cluster_rounds|refine|replicates|report|mpi|poison|slurm)|package_(install|deb)|python_(module|vtk_series))$" \
    --output-on-failure -j "$jobs" "$@" || rc=$?
  # e2e_mpi (when MPI is built) without leak detection: Open MPI leaks at exit, mostly from its
  # plugins, unloaded by then, so no suppression can name them (docs/faults.md "Sanitizers"). ASan's
  # and UBSan's other checks stay on. Not in the quick pass: it ran there alone on one core after
  # the rest (docs/history/ci-log.md); the Release suite runs it.
  if [ "${SANITIZE_QUICK:-0}" = 0 ]; then
    ASAN_OPTIONS="$ASAN_OPTIONS:detect_leaks=0" ctest --test-dir "$build" -R "^e2e_mpi$" --output-on-failure || rc=$?
  fi
  t2=$(date +%s)
  echo "sanitize address: ctest -L \"$labels\" (without the campaign, cluster, MPI, poison and Slurm end-to-end scripts, the package and Python tests) took $((t2 - t1)) s"
  if [ "${SANITIZE_QUICK:-0}" = 0 ]; then
    for t in campaign cluster cluster_rounds refine replicates report; do
      s=$(date +%s)
      if [ -f "$root/tests/e2e/${t}_test.sh" ]; then
        # 77: a part that cannot run instrumented was left out (replicates: its kill/resume).
        r=0; bash "$root/tests/e2e/${t}_test.sh" "$build/pipeflow" || r=$?
        case $r in 0) how=passed ;; 77) how="passed, a part skipped (exit 77)" ;; *) how="FAILED (exit $r)"; rc=1 ;; esac
        echo "sanitize address: tests/e2e/${t}_test.sh $how; took $(($(date +%s) - s)) s"
      fi
    done
  fi
  t3=$(date +%s)
  echo "sanitize address: build $((t1 - t0)) s, tests $((t3 - t1)) s, in all $((t3 - t0)) s; exit $rc"
  exit $rc
fi

# ---- thread: TSan reports go to files (one per process), the runs continue; count them at the end.
logs="$build/tsan-logs"
rm -rf "$logs"; mkdir -p "$logs"
export TSAN_OPTIONS="${TSAN_OPTIONS:-halt_on_error=0:exitcode=0:second_deadlock_stack=1:suppressions=$root/tests/faults/tsan.supp}:log_path=$logs/tsan"
bin="$build/pipeflow"
# TSan needs a narrow address-space layout; disable ASLR for the runs if setarch is there.
run() { if command -v setarch >/dev/null; then setarch "$(uname -m)" -R "$@"; else "$@"; fi; }
rc=0
echo "sanitize thread: tests/e2e/campaign_test.sh"
run bash "$root/tests/e2e/campaign_test.sh" "$bin" || rc=1
echo "sanitize thread: 2-thread campaign, checkpoints every 0.02 s, Ctrl-C, resume"
tmp="$(mktemp -d)"; trap 'rm -rf "$tmp"' EXIT
cat >"$tmp/spec.json" <<'J'
{"name": "tsan", "base": {"pipe": {"length": 0.05, "aspect_ratio": 4},
  "species": [{"diameter": 0.0024, "density": 2650, "volume_share": 0.5},
              {"diameter": 0.0018, "density": 2650, "volume_share": 0.5}],
  "initial": {"radial_speed": 0.2},
  "time": {"duration": 0.03, "transient": 0.01, "sample_interval": 0.002}},
 "grid": {"volume_fraction": [0.15, 0.25], "initial.seed": [1, 2, 3]}}
J
# Every run threaded inside once fewer runs are left than threads (the variable at 0: these runs
# are far below the size at which threads pay), so the tail steps on chunks shared by the pool.
export PIPEFLOW_THREAD_MIN_GRAINS=0
run "$bin" run "$tmp/spec.json" --db "$tmp/t.sqlite" --threads 2 --checkpoint-every 0.02 >"$tmp/run.log" 2>&1 &
pid=$!
sleep 4
run "$bin" status --db "$tmp/t.sqlite" >/dev/null 2>&1 || true
run "$bin" query --db "$tmp/t.sqlite" --format csv >/dev/null 2>&1 || true
kill -INT $pid 2>/dev/null || true
wait $pid || true
run "$bin" resume --db "$tmp/t.sqlite" --threads 2 --checkpoint-every 0.02 >>"$tmp/run.log" 2>&1 || { rc=1; tail -5 "$tmp/run.log"; }
n=$(run "$bin" query --db "$tmp/t.sqlite" --sql "SELECT count(*) FROM runs WHERE state = 'done'" --format csv | tail -1)
[ "$n" = "6" ] || { echo "sanitize thread: only $n of 6 runs done"; rc=1; }
echo "sanitize thread: threads inside one run (simulate --threads 3, helix, two species)"
run "$bin" simulate "$root/campaigns/scenes/helix50-D5-phi0.2.json" --quiet --threads 3 --out "$tmp/sim" \
  --set time.duration=0.01 --set time.transient=0 --set pipe.length=0.1 \
  --set 'species=[{"diameter":0.0024,"volume_share":0.5},{"diameter":0.0018,"volume_share":0.5}]' \
  >"$tmp/sim.log" 2>&1 || { rc=1; tail -5 "$tmp/sim.log"; }
grep -q '"engine_threads": 3' "$tmp/sim/summary.json" 2>/dev/null || { echo "sanitize thread: simulate did not step on 3 threads"; rc=1; }
echo "sanitize thread: the blocked neighbour build (2..5,000 blocks) and the threaded runs on 3-thread arenas"
# Without the campaign's PIPEFLOW_THREAD_MIN_GRAINS=0: the tests set their sizes themselves, and
# one checks the default threshold.
run env -u PIPEFLOW_THREAD_MIN_GRAINS "$build/tests/engine_unit_tests" --gtest_filter='Neighbors.*:Threads.*' \
  >"$tmp/unit.log" 2>&1 || { rc=1; tail -20 "$tmp/unit.log"; }
t2=$(date +%s)
reports=$(cat "$logs"/tsan.* 2>/dev/null | grep -c "WARNING: ThreadSanitizer" || true)
echo "sanitize thread: $reports ThreadSanitizer reports (in $logs); runs took $((t2 - t1)) s; build + runs $((t2 - t0)) s"
if [ "$reports" != "0" ]; then
  cat "$logs"/tsan.* | grep -A 30 "WARNING: ThreadSanitizer" | head -120
  rc=1
fi
exit $rc
