#!/usr/bin/env bash
# The sanitizer job: the library, the CLI, the unit tests and the fuzz
# targets built with clang, ASan + UBSan (undefined behaviour is fatal) and
# libFuzzer coverage at -O1 in build-asan; the tests run under the
# sanitizers, then the CI fuzz targets for FUZZ_SECONDS each, two at a time.
# Not run under the sanitizers: the browser tests and the playground's
# (Chromium and the WebAssembly engine are not sanitized), the format check,
# the Python package and notebook (the interpreter is not sanitized) and the
# CMake package consumer (it links with g++), and the second runs of the moment
# suites on the scalar special functions (*_scalar_math: the code around the
# special functions is that of the first runs, and the scalar path is a loop
# over the C library's functions). LeakSanitizer ignores only Open MPI's own
# leaks (tests/sanitizers/lsan.supp).
#
# Usage: bash scripts/sanitize.sh      (after scripts/setup.sh has installed clang)
# Environment: FUZZ_SECONDS (default 45), FUZZ_SEED (default 1), JOBS
# (default 2). The fixed seed makes CI's fuzzing repeat the same input
# sequence for the same code, so a red run replays; the long runs by hand
# (scripts/fuzz.sh) draw a new seed each time and search further.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

export LSAN_OPTIONS="suppressions=$PWD/tests/sanitizers/lsan.supp:print_suppressions=0"
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:strict_string_checks=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
# The build goes through tests/package/subproject, a project that adds covgame
# with add_subdirectory: so the subproject's consumer is built and run here
# too (add_subdirectory_consumer), at no extra compile cost.
cmake -S tests/package/subproject -B build-asan -G Ninja -DCOVGAME_SOURCE_DIR="$PWD" \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -gline-tables-only" \
  -DCMAKE_CXX_COMPILER=clang++-14 -DCOVGAME_SANITIZE=ON -DCOVGAME_BUILD_FUZZERS=ON \
  -DCOVGAME_BUILD_TESTS=ON -DCOVGAME_BUILD_BENCHMARKS=OFF -DCOVGAME_PYTHON=OFF >/dev/null
cmake --build build-asan -j"${JOBS:-2}"
# Excluded here, run below or by the gcc build:
#  - sweep_mpi_matches_threads runs below with leak detection off: Open MPI
#    unloads its dlopen'ed components before LeakSanitizer reports, so their
#    allocations show as "<unknown module>" and no suppression can name them
#    (ASan and UBSan still check the run).
ctest --test-dir build-asan --output-on-failure -j"${JOBS:-2}" \
  -E '^(viewer_browser_test|playground_wasm_build|playground_engine_test|playground_browser_test|clang_format_check|cmake_package_consumer|sweep_mpi_matches_threads|[a-z_]+_scalar_math)$'
ASAN_OPTIONS="${ASAN_OPTIONS}:detect_leaks=0" \
  ctest --test-dir build-asan --output-on-failure -R '^sweep_mpi_matches_threads$'

# Every fuzz target, two at a time (the machine has two cores), for
# FUZZ_SECONDS each: 45 s keeps the seven of them within three minutes of
# CI; the long runs are by hand (docs/architecture.md, "Testing").
ci_targets=(voronoi moments scenario sweep run_dir analysis_dir sweep_results)
status=0
for ((k = 0; k < ${#ci_targets[@]}; k += 2)); do
  pids=()
  for t in "${ci_targets[@]:k:2}"; do
    BUILD_DIR=build-asan bash scripts/fuzz.sh "$t" "${FUZZ_SECONDS:-45}" -seed="${FUZZ_SEED:-1}" &
    pids+=($!)
  done
  for pid in "${pids[@]}"; do wait "$pid" || status=1; done
done
exit "$status"
