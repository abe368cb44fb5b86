#!/usr/bin/env bash
# Builds (if needed) and runs the libFuzzer targets of tests/fuzz.
#
# Usage: bash scripts/fuzz.sh TARGET SECONDS [LIBFUZZER_FLAG...]
#        bash scripts/fuzz.sh all SECONDS [LIBFUZZER_FLAG...]
#        bash scripts/fuzz.sh list
# TARGET is a file name tests/fuzz/fuzz_TARGET.cc without the prefix
# (scenario, sweep, voronoi, moments, run_dir, analysis_dir, sweep_results).
#
# Environment:
#   BUILD_DIR      build directory (default build-fuzz); configured with
#                  clang++-14, ASan + UBSan and COVGAME_BUILD_FUZZERS=ON when
#                  it does not exist yet
#   FUZZ_PARALLEL  targets run at the same time by `all` (default 1)
#   FUZZ_NICE      niceness of the fuzzer processes (default 10)
#   JOBS           build jobs (default 2)
#
# The seed corpus tests/fuzz/corpus/TARGET is read, never written: new inputs
# go to BUILD_DIR/fuzz-corpus/TARGET, crashes to BUILD_DIR/fuzz-artifacts/TARGET,
# the log to BUILD_DIR/fuzz-logs/TARGET.log. Exits non-zero when a target
# finds a crash, a leak, undefined behaviour or a broken invariant.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

build_dir=${BUILD_DIR:-build-fuzz}
all_targets=()
for file in tests/fuzz/fuzz_*.cc; do
  name=${file#tests/fuzz/fuzz_}
  all_targets+=("${name%.cc}")
done

usage() {
  echo "usage: bash scripts/fuzz.sh TARGET|all SECONDS [LIBFUZZER_FLAG...]; targets: ${all_targets[*]}" >&2
  exit 2
}
if [[ ${1:-} == list ]]; then
  printf '%s\n' "${all_targets[@]}"
  exit 0
fi
[[ $# -ge 2 && $2 =~ ^[0-9]+$ ]] || usage
target=$1
seconds=$2
shift 2
if [[ $target == all ]]; then
  targets=("${all_targets[@]}")
else
  [[ -f tests/fuzz/fuzz_$target.cc ]] || usage
  targets=("$target")
fi

if [[ ! -f $build_dir/CMakeCache.txt ]]; then
  # -O1: the sanitizers' usual level; it builds in about half the time of -O3
  # and runs fast enough for the fuzzer.
  cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -gline-tables-only" \
    -DCMAKE_CXX_COMPILER=clang++-14 -DCOVGAME_BUILD_FUZZERS=ON \
    -DCOVGAME_BUILD_TESTS=OFF -DCOVGAME_BUILD_BENCHMARKS=OFF -DCOVGAME_MPI=OFF >/dev/null
fi
build_targets=()
for t in "${targets[@]}"; do build_targets+=("fuzz_$t"); done
cmake --build "$build_dir" -j"${JOBS:-2}" --target "${build_targets[@]}"

export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1}

# Runs one target; prints one line with its executions and result.
run_one() {
  local t=$1
  shift
  local corpus=$build_dir/fuzz-corpus/$t artifacts=$build_dir/fuzz-artifacts/$t/
  local log=$build_dir/fuzz-logs/$t.log
  mkdir -p "$corpus" "$artifacts" "$(dirname "$log")"
  local status=0
  # -max_len: inputs up to 4 kB (the seeds are smaller; longer files only
  # slow the search). -timeout: one input taking 10 s is a hang.
  nice -n "${FUZZ_NICE:-10}" "$build_dir/fuzz/fuzz_$t" "$corpus" "tests/fuzz/corpus/$t" \
    -max_total_time="$seconds" -max_len=4096 -timeout=10 -rss_limit_mb=2048 \
    -print_final_stats=1 -artifact_prefix="$artifacts" "$@" >"$log" 2>&1 || status=$?
  local runs
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  if [[ $status -eq 0 ]]; then
    echo "fuzz $t: ok, ${runs:-?} executions in ${seconds} s"
  else
    echo "fuzz $t: FAILED (exit $status), ${runs:-?} executions; log $log, inputs in $artifacts" >&2
    grep -m 5 -E 'ERROR|runtime error|invariant broken|deadly signal' "$log" >&2 || true
    # The failing input itself, so that a log from another machine is enough
    # to replay it: base64 -d > FILE, then BUILD_DIR/fuzz/fuzz_TARGET FILE.
    grep -a -m 2 -E '^(input: |Base64: )' "$log" | cut -c1-4000 >&2 || true
  fi
  return "$status"
}

failed=0
pids=()
names=()
for t in "${targets[@]}"; do
  run_one "$t" "$@" &
  pids+=($!)
  names+=("$t")
  if ((${#pids[@]} >= ${FUZZ_PARALLEL:-1})); then
    wait "${pids[0]}" || failed=1
    pids=("${pids[@]:1}")
  fi
done
for pid in "${pids[@]}"; do wait "$pid" || failed=1; done
exit "$failed"
