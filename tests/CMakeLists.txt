# Tests mirror the sources: tests/engine/..., tests/db/..., tests/sweep/..., tests/analysis/...,
# and the binary end to end in tests/e2e, tests/bad_input and tests/faults. One section per room
# below; each entry carries one label:
#   unit        quick checks of one claim (ctest -L unit; the sanitizer quick pass runs these)
#   validation  the physics against closed forms and published references (docs/validation.md)
#   stress      long runs and fault injection (docs/faults.md)
#   docs        the documents' commands and scripts, run as written
# pipeflow_test(NAME LABEL LIBRARY SOURCES...) builds one GoogleTest binary that links only
# LIBRARY (the library it tests: pipeflow_engine, pipeflow_db, pipeflow_analysis, pipeflow_plot or
# pipeflow_sweep) and registers its tests with ctest under LABEL.
# COST: ctest -j starts the costliest tests first, and a clean clone has no timing data yet: the
# longest scripts of the unit label carry a COST so that none of them starts last and runs alone
# while the other cores idle (measured: docs/history/ci-log.md).
include(GoogleTest)
function(pipeflow_test name label library)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE ${library} GTest::gtest GTest::gtest_main pipeflow_warnings)
  # GoogleTest's header parsed once per test binary instead of once per test file.
  target_precompile_headers(${name} PRIVATE <gtest/gtest.h>)
  gtest_discover_tests(${name} PROPERTIES LABELS ${label} DISCOVERY_TIMEOUT 60)
  if(label STREQUAL "unit")
    set_property(GLOBAL APPEND PROPERTY PIPEFLOW_QUICK_TEST_BINARIES ${name})
  endif()
endfunction()

# ---- engine/ -------------------------------------------------------------------------------------
# Scenes, neighbours, contact laws, the integrator, threads inside a run.
pipeflow_test(engine_unit_tests unit pipeflow_engine
  engine/scene_test.cpp engine/texture_test.cpp engine/init_test.cpp engine/neighbors_test.cpp
  engine/material_test.cpp engine/checkpoint_test.cpp engine/rebuild_criterion_test.cpp
  engine/contact_onsets_test.cpp engine/observers_test.cpp engine/variable_step_test.cpp
  engine/vec3_array_test.cpp engine/simd_test.cpp engine/kernels/kick_drift_test.cpp
  engine/contact/batch_test.cpp engine/threads_test.cpp)
pipeflow_test(engine_validation_tests validation pipeflow_engine
  engine/impact_validation_test.cpp engine/chung_ooi_test.cpp engine/pipe_validation_test.cpp)
# The Chung & Ooi Test 4 table of chung_ooi_test.cpp against its reference, computed independently
# of the engine (tests/engine/chung_ooi_reference.py: the contact-point equations in Python).
add_test(NAME chung_ooi_reference COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/engine/chung_ooi_reference.py
         --check ${CMAKE_CURRENT_SOURCE_DIR}/engine/chung_ooi_test.cpp)
set_tests_properties(chung_ooi_reference PROPERTIES LABELS validation TIMEOUT 120)
pipeflow_test(engine_stress_tests stress pipeflow_engine engine/stress_test.cpp)

# ---- db/: the results file -----------------------------------------------------------------------
pipeflow_test(db_unit_tests unit pipeflow_db db/sqlite_test.cpp db/store_test.cpp db/merge_test.cpp)

# ---- sweep/ --------------------------------------------------------------------------------------
# Specs, runs, the run driver; refinement and replicates (docs/campaigns.md).
pipeflow_test(sweep_unit_tests unit pipeflow_sweep sweep/spec_test.cpp sweep/scene_run_test.cpp sweep/wire_test.cpp
  sweep/adaptive_step_test.cpp
  sweep/run_results_test.cpp sweep/run_driver_test.cpp sweep/process_deaths_test.cpp sweep/cost_probe_test.cpp
  sweep/run_ledger_test.cpp)
# The refinement rule on synthetic boundaries, the refine and replicates spec blocks.
pipeflow_test(refine_unit_tests unit pipeflow_sweep sweep/refine_test.cpp sweep/refine_spec_test.cpp
  sweep/replicates_test.cpp)

# ---- analysis/ and analysis/plot/ ----------------------------------------------------------------
# Each routine on synthetic input with a known answer; figures are pictures.
pipeflow_test(analysis_unit_tests unit pipeflow_analysis analysis/flux_regime_test.cpp
  analysis/wave_speed_test.cpp analysis/segregation_test.cpp analysis/fundamental_test.cpp
  analysis/run_analysis_test.cpp analysis/radial_segregation_test.cpp analysis/growth_test.cpp
  analysis/index_history_test.cpp analysis/layering_test.cpp analysis/core_share_test.cpp
  analysis/convergence_test.cpp)
pipeflow_test(plot_unit_tests unit pipeflow_plot analysis/plot_test.cpp)
# The statistics of the reproduction's tables (scripts/seg_stats.py); Debian's interpreter, where
# python3-numpy and python3-scipy install (scripts/setup.sh).
add_test(NAME analysis_seg_stats COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/analysis/seg_stats_test.py)
set_tests_properties(analysis_seg_stats PROPERTIES LABELS unit COST 5)

# ---- cli/: the binary end to end -----------------------------------------------------------------
# Commands, bad input, campaigns (tests/e2e, tests/bad_input).
# --help, JSON output, every command's happy path and its usage errors.
add_test(NAME e2e_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/e2e/cli_test.sh $<TARGET_FILE:pipeflow>
         ${PROJECT_SOURCE_DIR})
set_tests_properties(e2e_cli PROPERTIES LABELS unit COST 55)
# Bad input: every malformed scene or spec of tests/bad_input/cases.tsv exits 2 with its error
# naming the field, and writes nothing (docs/bad-input.md).
add_test(NAME bad_input COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bad_input/run_cases.sh $<TARGET_FILE:pipeflow>)
set_tests_properties(bad_input PROPERTIES LABELS unit TIMEOUT 600 COST 70)
# Every shipped campaign spec passes `plan` (the long campaigns are not CI work, their specs are).
add_test(NAME e2e_campaign_specs COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/e2e/campaign_specs_test.sh $<TARGET_FILE:pipeflow>)
set_tests_properties(e2e_campaign_specs PROPERTIES LABELS unit COST 5)
# Run ids of existing scenes do not change with new scene keys (output.vtk_every): the shipped
# specs' ids against the list computed by the code before the key existed.
add_test(NAME e2e_run_ids COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/e2e/run_ids_test.sh $<TARGET_FILE:pipeflow>
         ${PROJECT_SOURCE_DIR})
set_tests_properties(e2e_run_ids PROPERTIES LABELS unit)
# A campaign killed with SIGKILL and resumed equals an uninterrupted one.
add_test(NAME e2e_campaign COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/e2e/campaign_test.sh $<TARGET_FILE:pipeflow>)
set_tests_properties(e2e_campaign PROPERTIES LABELS unit TIMEOUT 600)
# Self-refining phase diagrams: a refined campaign, killed and resumed (tests/e2e/refine_test.sh).
add_test(NAME e2e_refine COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/e2e/refine_test.sh $<TARGET_FILE:pipeflow>)
set_tests_properties(e2e_refine PROPERTIES LABELS unit TIMEOUT 600)
# Replicates: seeds until the error target, killed and resumed (tests/e2e/replicates_test.sh).
# Under a sanitizer it leaves the kill/resume part out and exits 77: skipped, not passed.
add_test(NAME e2e_replicates COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/e2e/replicates_test.sh $<TARGET_FILE:pipeflow>)
set_tests_properties(e2e_replicates PROPERTIES LABELS unit TIMEOUT 600 SKIP_RETURN_CODE 77)

# ---- cli/: analysis, figures and the report ------------------------------------------------------
add_test(NAME e2e_analysis COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/e2e/analysis_test.sh $<TARGET_FILE:pipeflow>)
set_tests_properties(e2e_analysis PROPERTIES LABELS unit TIMEOUT 600 COST 30)
# The HTML report: parses, every embedded image decodes (tests/e2e/check_report.py).
add_test(NAME e2e_report COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/e2e/report_test.sh $<TARGET_FILE:pipeflow>)
set_tests_properties(e2e_report PROPERTIES LABELS unit TIMEOUT 300)

# ---- cli/ and sweep/ on a cluster ----------------------------------------------------------------
# Shards and merges, Slurm, MPI (docs/cluster.md).
add_test(NAME e2e_cluster COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/e2e/cluster_test.sh $<TARGET_FILE:pipeflow>)
set_tests_properties(e2e_cluster PROPERTIES LABELS unit TIMEOUT 300)
add_test(NAME e2e_cluster_rounds COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/e2e/cluster_rounds_test.sh $<TARGET_FILE:pipeflow>)
set_tests_properties(e2e_cluster_rounds PROPERTIES LABELS unit TIMEOUT 300)
# MPI mode ("MPI"), only when built with MPI: mpirun --oversubscribe -n 3 equals a local run byte
# for byte; a worker rank killed with SIGKILL, then resume --mpi, equals it too; a bad spec under
# --mpi exits 2 and writes nothing.
# Built without MPI (none found, or PIPEFLOW_MPI=OFF), e2e_mpi is still registered: it says why
# and exits 77, so ctest lists it as skipped instead of leaving it out unseen.
if(PIPEFLOW_HAVE_MPI)
  add_test(NAME e2e_mpi COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/e2e/mpi_test.sh $<TARGET_FILE:pipeflow> ${MPIEXEC_EXECUTABLE})
  set_tests_properties(e2e_mpi PROPERTIES LABELS unit TIMEOUT 300 RUN_SERIAL TRUE)
else()
  add_test(NAME e2e_mpi COMMAND bash -c
           "echo 'SKIPPED: pipeflow was built without MPI (PIPEFLOW_MPI=${PIPEFLOW_MPI}: OFF, or AUTO and no MPI library found)'; exit 77")
  set_tests_properties(e2e_mpi PROPERTIES LABELS unit SKIP_RETURN_CODE 77)
endif()
set(PIPEFLOW_POISON_MPI "")
if(PIPEFLOW_HAVE_MPI)
  set(PIPEFLOW_POISON_MPI ${MPIEXEC_EXECUTABLE})
endif()
# Real Slurm ("Under a real Slurm"): a one-node cluster started by the test, skipped (77) where
# its daemons cannot start.
add_test(NAME e2e_slurm COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/e2e/slurm_test.sh $<TARGET_FILE:pipeflow> ${PIPEFLOW_POISON_MPI})
set_tests_properties(e2e_slurm PROPERTIES LABELS unit TIMEOUT 400 RUN_SERIAL TRUE SKIP_RETURN_CODE 77)

# ---- faults (docs/faults.md) ---------------------------------------------------------------------
# Poison runs ("Poison runs"): a run that kills its process is failed at its third death in a
# row, locally (SIGSEGV, SIGKILL) and under MPI (a worker rank dies); the others finish with the
# local bytes.
add_test(NAME e2e_poison COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/e2e/poison_test.sh $<TARGET_FILE:pipeflow> ${PIPEFLOW_POISON_MPI})
set_tests_properties(e2e_poison PROPERTIES LABELS unit TIMEOUT 300 RUN_SERIAL TRUE)
# Fault injection, label stress: SIGKILL at >= 20 random moments and inside checkpoint writes /
# result commits (gdb) with resumes; disk full, read-only file, two runners, corrupted
# checkpoints; thread-count and session independence. Long variants:
# tests/faults/kill_resume.sh BIN 200 --targeted 28.
# A part that needs what this machine may lack (gdb that can attach, root for mounts, setpriv) is
# an entry of its own that exits 77 without it: ctest shows it as skipped, never as passed.
set(_faults ${CMAKE_CURRENT_SOURCE_DIR}/faults)
add_test(NAME faults_kill_resume COMMAND bash ${_faults}/kill_resume.sh $<TARGET_FILE:pipeflow> 20 --targeted 0)
add_test(NAME faults_kill_targeted COMMAND bash ${_faults}/kill_resume.sh $<TARGET_FILE:pipeflow> 0 --targeted 7 --require-gdb)
add_test(NAME faults_scenarios COMMAND bash ${_faults}/faults.sh $<TARGET_FILE:pipeflow>
         disk-full-rlimit two-runners corrupt-checkpoint)
add_test(NAME faults_disk_full COMMAND bash ${_faults}/faults.sh $<TARGET_FILE:pipeflow> disk-full)
add_test(NAME faults_read_only COMMAND bash ${_faults}/faults.sh $<TARGET_FILE:pipeflow> read-only)
add_test(NAME faults_read_only_mount COMMAND bash ${_faults}/faults.sh $<TARGET_FILE:pipeflow> read-only-mount)
add_test(NAME faults_threads_repro COMMAND bash ${_faults}/threads_repro.sh $<TARGET_FILE:pipeflow>)
set_tests_properties(faults_kill_resume faults_kill_targeted faults_scenarios faults_disk_full faults_read_only
                     faults_read_only_mount faults_threads_repro PROPERTIES
                     LABELS stress TIMEOUT 400 RUN_SERIAL TRUE SKIP_RETURN_CODE 77)
# Every write of the results file failing once (docs/faults.md §5): a test VFS fails the Nth
# xWrite/xSync/xTruncate of a 3-run campaign, of one save_checkpoint and of one merge_from; each
# N in its own process, then resumed. ctest takes the campaign's first and last writes and a stride
# between (PIPEFLOW_IO_SWEEP=full build/tests/io_failure_test: every N). Not RUN_SERIAL: nothing in
# it depends on timing.
add_executable(io_failure_test faults/io_failure_test.cpp)
target_link_libraries(io_failure_test PRIVATE pipeflow_sweep SQLite::SQLite3 GTest::gtest GTest::gtest_main
                      pipeflow_warnings)
gtest_discover_tests(io_failure_test TEST_PREFIX faults_io. DISCOVERY_TIMEOUT 60
                     PROPERTIES LABELS stress TIMEOUT 900)

# ---- docs ----------------------------------------------------------------------------------------
# The README's and the tutorial's command blocks, scripts/demo.sh, and the paper's number
# scripts on short versions of the segregation campaigns (label docs: run by scripts/test.sh,
# not by the sanitizer pass, whose binary is no Release build).
add_test(NAME e2e_docs_commands COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/e2e/docs_commands_test.sh $<TARGET_FILE:pipeflow>)
add_test(NAME e2e_paper_scripts COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/e2e/paper_scripts_test.sh $<TARGET_FILE:pipeflow>)
set_tests_properties(e2e_paper_scripts e2e_docs_commands PROPERTIES LABELS docs TIMEOUT 900 COST 60)

# ---- python/ -------------------------------------------------------------------------------------
# The Python module (docs/python.md), when built: pytest files against the CLI, each under
# tests/python/run.py (exit 77 when a module they need is missing).
if(TARGET _pipeflow)
  set(_py_env PIPEFLOW_BIN=$<TARGET_FILE:pipeflow> PYTHONPATH=${PIPEFLOW_PYTHON_DIR}:${CMAKE_CURRENT_SOURCE_DIR}/python)
  add_test(NAME python_module COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/python/run.py
           ${CMAKE_CURRENT_SOURCE_DIR}/python/test_module.py matplotlib)
  add_test(NAME python_vtk_series COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/python/run.py
           ${CMAKE_CURRENT_SOURCE_DIR}/python/test_vtk_series.py vtkmodules.vtkIOXML)
  set_tests_properties(python_module python_vtk_series PROPERTIES LABELS unit TIMEOUT 600
                       SKIP_RETURN_CODE 77 ENVIRONMENT "${_py_env}")
endif()

# ---- cmake/: install and package (docs/install.md) ----------------------------------------------
# cmake --install into a fresh prefix and a project built against it;
# cpack -G DEB installed with dpkg -i and removed (root only, else 77).
add_test(NAME package_install COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/package/install_test.sh ${PROJECT_BINARY_DIR}
         ${PROJECT_SOURCE_DIR})
add_test(NAME package_deb COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/package/deb_test.sh ${PROJECT_BINARY_DIR}
         ${PROJECT_SOURCE_DIR})
set_tests_properties(package_install package_deb PROPERTIES LABELS unit TIMEOUT 900 RUN_SERIAL TRUE
                     SKIP_RETURN_CODE 77)

# ---- bench ---------------------------------------------------------------------------------------
# Benchmark programs, not registered with ctest: tests/bench/dt (time step against error).
if(PIPEFLOW_BUILD_BENCH)
  add_subdirectory(bench/dt)
endif()

# What `ctest -L unit` needs, and no more: the binary and the unit gtest binaries (not the
# validation or stress ones, io_failure_test or the benchmarks). The quick sanitizer pass of CI
# builds only this (scripts/sanitize.sh address with SANITIZE_QUICK=1).
get_property(pipeflow_quick_binaries GLOBAL PROPERTY PIPEFLOW_QUICK_TEST_BINARIES)
add_custom_target(pipeflow_quick_tests DEPENDS pipeflow ${pipeflow_quick_binaries})
if(TARGET _pipeflow)
  add_dependencies(pipeflow_quick_tests _pipeflow)
endif()
