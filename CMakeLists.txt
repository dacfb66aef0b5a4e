cmake_minimum_required(VERSION 3.22)
project(pipeflow VERSION 0.2.0 LANGUAGES CXX)

# Release by default: the engine is useless at -O0.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# Position-independent code everywhere: the Python module (a shared object) links the same static
# libraries as the binary.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

option(PIPEFLOW_NATIVE "Tune for the build machine (-march=native)" OFF)
option(PIPEFLOW_BUILD_TESTS "Build the GoogleTest suite" ON)
option(PIPEFLOW_BUILD_BENCH "Build the Google Benchmark programs" ON)

add_library(pipeflow_warnings INTERFACE)
# -Wno-psabi: the lane types of engine/simd.hpp (AVX, AVX-512 vectors) cross only always-inline
# calls inside functions compiled for their instruction set, so the ABI notes about passing them
# are moot (GCC issues them at template instantiation, past any #pragma).
target_compile_options(pipeflow_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
  -Wno-sign-conversion -Wno-psabi)
if(PIPEFLOW_NATIVE)
  add_compile_options(-march=native)
endif()
# No multiply-add contraction: with FMA units (-march=native, the AVX-512 grain loops of
# engine/simd.hpp) a*b+c would round once instead of twice and the bits would depend on the CPU.
add_compile_options(-ffp-contract=off)
# sqrt sets no errno (nothing here reads it): a square root is then one instruction, and the
# lane loops of engine/simd.hpp's simd::sqrt become one vector square root. The values are the
# same (IEEE square roots are correctly rounded either way).
add_compile_options(-fno-math-errno)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(TBB REQUIRED)
find_package(CLI11 REQUIRED)
find_package(OpenSSL REQUIRED)  # SHA-256 of canonical run parameters
find_package(SQLite3 REQUIRED)

# MPI mode of `pipeflow run|resume --mpi` (docs/cluster.md): AUTO builds it when an MPI
# library is found (Debian: libopenmpi-dev), ON requires one, OFF never builds it. Without it the
# binary refuses --mpi (exit 2) and everything else is the same. The C API is used; FindMPI's CXX
# component supplies it to a C++-only project (MPI_CXX_SKIP_MPICXX: no deprecated C++ bindings).
set(PIPEFLOW_MPI AUTO CACHE STRING "Build the MPI mode (run --mpi): AUTO (if MPI is found), ON, OFF")
set_property(CACHE PIPEFLOW_MPI PROPERTY STRINGS AUTO ON OFF)
set(PIPEFLOW_HAVE_MPI OFF)
if(NOT PIPEFLOW_MPI STREQUAL "OFF")
  set(MPI_CXX_SKIP_MPICXX ON)
  if(PIPEFLOW_MPI STREQUAL "ON")
    find_package(MPI REQUIRED COMPONENTS CXX)
  else()
    find_package(MPI COMPONENTS CXX)
  endif()
  if(MPI_CXX_FOUND)
    set(PIPEFLOW_HAVE_MPI ON)
  endif()
endif()
message(STATUS "pipeflow: MPI mode (run --mpi): ${PIPEFLOW_HAVE_MPI}")

# The one version string: the binary's --version and the engine version stored with every run
# (PIPEFLOW_VERSION, e.g. "0.2.0"), from project(... VERSION) above.
add_library(pipeflow_version INTERFACE)
target_compile_definitions(pipeflow_version INTERFACE PIPEFLOW_VERSION="${PROJECT_VERSION}")

# One library target per folder; the arrows point one way (docs/architecture.md):
#   cli -> sweep -> engine, db, analysis;  cli -> analysis/plot (cairo);  engine, db, analysis -> nothing of ours
add_subdirectory(engine)
add_subdirectory(analysis)
add_subdirectory(db)
add_subdirectory(sweep)
add_subdirectory(cli)

# The Python module (docs/python.md): built when pybind11 is found (Debian pybind11-dev), for the
# interpreter a fresh Debian machine has (/usr/bin/python3, whose python3-numpy and python3-pandas
# the module uses). The static libraries it links are then compiled position-independent.
set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python the module is built for")
find_package(Python3 COMPONENTS Interpreter Development.Module)
if(Python3_FOUND)
  set(PYBIND11_FINDPYTHON ON)
  find_package(pybind11 CONFIG QUIET)
endif()
if(pybind11_FOUND)
  add_subdirectory(python)
endif()
message(STATUS "pipeflow: Python module: ${pybind11_FOUND} (${Python3_EXECUTABLE})")

include(cmake/install.cmake)
include(cmake/package.cmake)

if(PIPEFLOW_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

# Benchmark programs (not tests, not in ctest; docs/performance.md). pipeflow_micro_bench needs
# Google Benchmark (Debian libbenchmark-dev) and is skipped without it.
if(PIPEFLOW_BUILD_BENCH)
  find_package(benchmark QUIET)
  if(NOT benchmark_FOUND)
    message(STATUS "pipeflow: Google Benchmark not found, pipeflow_micro_bench is not built")
  endif()
  add_subdirectory(tests/bench/micro)
endif()

# ---- PIPEFLOW_SANITIZE, PIPEFLOW_EXECUTABLE_FLAGS --------------------------------------------------
# -DPIPEFLOW_SANITIZE=address,undefined (or thread, or any list -fsanitize= accepts) builds every
# target of the project with -fsanitize=<list> -fno-omit-frame-pointer -g1 (line tables, enough
# for the reports' file:line; the build type may ask for more); UBSan findings abort
# the program (-fno-sanitize-recover=undefined) so that tests fail on them. Default: empty (off).
# Use a separate build folder: scripts/sanitize.sh address|thread (build-asan, build-tsan).
# -DPIPEFLOW_EXECUTABLE_FLAGS="-O0" adds flags to the executables only (the CLI and the test
# programs), after the build type's: the quick sanitizer pass of CI compiles them at -O0 while the
# libraries, where the time of a test is spent, stay at the build type's -O1 (docs/faults.md, "CI").
# These blocks run after every target exists, so they walk the directory tree and add the flags to
# each compiled target (static libraries get compile flags, executables also link flags).
set(PIPEFLOW_SANITIZE "" CACHE STRING
    "Sanitizers for every target, e.g. address,undefined or thread (empty: none)")
set(PIPEFLOW_EXECUTABLE_FLAGS "" CACHE STRING
    "Extra compile flags for the executables only (CLI and test programs), e.g. -O0; empty: none")
set(_pf_sanitize_flags "")
if(PIPEFLOW_SANITIZE)
  if(PIPEFLOW_SANITIZE MATCHES "thread" AND PIPEFLOW_SANITIZE MATCHES "address")
    message(FATAL_ERROR "PIPEFLOW_SANITIZE: thread cannot be combined with address")
  endif()
  # (GCC 12 with sanitizers warns "may be used uninitialized" inside <regex> and <functional>.)
  set(_pf_sanitize_flags -fsanitize=${PIPEFLOW_SANITIZE} -fno-omit-frame-pointer -g1
      $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
  if(PIPEFLOW_SANITIZE MATCHES "undefined")
    list(APPEND _pf_sanitize_flags -fno-sanitize-recover=undefined)
  endif()
endif()
separate_arguments(_pf_executable_flags UNIX_COMMAND "${PIPEFLOW_EXECUTABLE_FLAGS}")
function(_pf_flag_directory dir)
  get_property(targets DIRECTORY "${dir}" PROPERTY BUILDSYSTEM_TARGETS)
  foreach(target IN LISTS targets)
    get_target_property(type ${target} TYPE)
    if(_pf_sanitize_flags AND type MATCHES "^(STATIC_LIBRARY|OBJECT_LIBRARY|SHARED_LIBRARY|MODULE_LIBRARY|EXECUTABLE)$")
      target_compile_options(${target} PRIVATE ${_pf_sanitize_flags})
    endif()
    if(_pf_sanitize_flags AND type MATCHES "^(SHARED_LIBRARY|MODULE_LIBRARY|EXECUTABLE)$")
      target_link_options(${target} PRIVATE ${_pf_sanitize_flags})
    endif()
    if(_pf_executable_flags AND type STREQUAL "EXECUTABLE")
      target_compile_options(${target} PRIVATE ${_pf_executable_flags})
    endif()
  endforeach()
  get_property(subdirectories DIRECTORY "${dir}" PROPERTY SUBDIRECTORIES)
  foreach(subdirectory IN LISTS subdirectories)
    _pf_flag_directory("${subdirectory}")
  endforeach()
endfunction()
if(_pf_sanitize_flags OR _pf_executable_flags)
  _pf_flag_directory("${PROJECT_SOURCE_DIR}")
endif()
if(PIPEFLOW_SANITIZE)
  message(STATUS "pipeflow: every target built with -fsanitize=${PIPEFLOW_SANITIZE}")
endif()
if(_pf_executable_flags)
  message(STATUS "pipeflow: executables built with ${PIPEFLOW_EXECUTABLE_FLAGS} as well")
endif()
# ---- end PIPEFLOW_SANITIZE, PIPEFLOW_EXECUTABLE_FLAGS ---------------------------------------------

# ---- PIPEFLOW_FUZZ (bad input, docs/bad-input.md): libFuzzer target tests/fuzz/spec_fuzzer -----
# OFF by default; needs clang++ (-DCMAKE_CXX_COMPILER=clang++). scripts/fuzz.sh configures a
# separate build-fuzz/ with it and runs the fuzzer. The normal build does not read tests/fuzz/.
option(PIPEFLOW_FUZZ "Build the libFuzzer target spec_fuzzer (clang, -fsanitize=fuzzer,address,undefined)" OFF)
if(PIPEFLOW_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
# ---- end PIPEFLOW_FUZZ ------------------------------------------------------------------------
