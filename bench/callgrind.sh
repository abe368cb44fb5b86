#!/usr/bin/env bash
# Instructions per evaluation (Ir, counted by valgrind's callgrind), which,
# unlike wall time, do not depend on the machine's load.
#
# Runs build/bench/eval_driver under callgrind on the benchmark cases of
# bench/eval_bench.cc, once with K and once with 2K evaluations, and takes
# Ir per evaluation = (Ir(2K) - Ir(K)) / K, so that start-up, the state's
# construction and first-call initialisation cancel. The anisotropic cases
# mirror the isotropic ones (eval_bench's side-by-side pairs). The "reused"
# rows evaluate through one GameEvaluator into one GameEvaluation (as the
# ODE field does, GameField), the others through EvaluateGame, which
# returns a new GameEvaluation each time. COVGAME_THREADS=1; Ir
# are summed over every thread. Prints a table: case, Ir per evaluation,
# pairs listed (GameEvaluation::pairs), Ir per pair.
#
# Usage: bash bench/callgrind.sh [--large] [--build DIR] [--keep DIR]
#   --large      also the M = 10^4, N = 10^3 case (about 1.5 minutes under
#                callgrind, against 15 seconds for the other two)
#   --build DIR  the CMake build directory (default build); configured as
#                Release when absent, and eval_driver is built in it
#   --keep DIR   keep the 2K runs' callgrind.out files there, for
#                callgrind_annotate (the top functions of a case)
# Needs valgrind (Debian package valgrind); installed with apt-get when
# missing and running as root.
set -euo pipefail

cd "$(dirname "${BASH_SOURCE[0]}")/.."

build=build
keep=""
large=0
while (($# > 0)); do
  case "$1" in
    --large) large=1 ;;
    --build)
      build=${2:?"callgrind.sh: --build needs a directory"}
      shift
      ;;
    --keep)
      keep=${2:?"callgrind.sh: --keep needs a directory"}
      shift
      ;;
    *)
      echo "callgrind.sh: unknown argument '$1' (use --large, --build DIR, --keep DIR)" >&2
      exit 2
      ;;
  esac
  shift
done

if ! command -v valgrind >/dev/null 2>&1; then
  if [[ $(id -u) -eq 0 ]]; then
    apt-get install -y valgrind >/dev/null || { apt-get update >/dev/null && apt-get install -y valgrind >/dev/null; }
  else
    echo "callgrind.sh: valgrind is missing; install it with 'apt-get install valgrind' (as root)" >&2
    exit 1
  fi
fi

if [[ ! -f "$build/CMakeCache.txt" ]]; then
  cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
fi
build_type=$(sed -n 's/^CMAKE_BUILD_TYPE:[A-Z]*=//p' "$build/CMakeCache.txt")
if [[ "$build_type" != "Release" ]]; then
  echo "callgrind.sh: $build is a '$build_type' build; counts are meant for Release (use --build DIR)" >&2
  exit 1
fi
cmake --build "$build" -j"${JOBS:-2}" --target eval_driver >/dev/null
driver="$build/bench/eval_driver"

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
[[ -n "$keep" ]] && mkdir -p "$keep"

# Total Ir of one callgrind run of K evaluations of a case (mode: "" or
# reuse); sets pairs.
run_case() {
  local name=$1 evaluations=$2 mode=$3 out="$work/callgrind.out.$1$3.$2"
  COVGAME_THREADS=1 valgrind --tool=callgrind --callgrind-out-file="$out" \
    "$driver" "$name" "$evaluations" $mode >"$work/stdout" 2>"$work/stderr" || {
    echo "callgrind.sh: eval_driver $name $evaluations failed:" >&2
    cat "$work/stderr" >&2
    exit 1
  }
  pairs=$(sed -n 's/.* pairs=\([0-9]*\).*/\1/p' "$work/stdout")
  # The totals line of the profile (one event, Ir).
  ir_total=$(sed -n 's/^\(totals\|summary\): *\([0-9]*\).*/\2/p' "$out" | tail -1)
  if [[ -z "$ir_total" || -z "$pairs" ]]; then
    echo "callgrind.sh: could not read the counts of eval_driver $name $evaluations" >&2
    exit 1
  fi
}

# case name, K, label, mode (optional: reuse)
cases=("3v3 200 3v3-field" "1000 4 M=1000,N=100"
  "3v3a 200 3v3-anisotropic" "1000a 4 M=1000,aniso"
  "3v3 200 3v3-field-reused reuse" "3v3a 200 3v3-aniso-reused reuse")
((large)) && cases+=("10000 1 M=10^4,N=10^3")

printf '| %-22s | %16s | %8s | %10s |\n' "case" "Ir / evaluation" "pairs" "Ir / pair"
printf '|%s|%s|%s|%s|\n' "------------------------" "------------------" "----------" "------------"
for entry in "${cases[@]}"; do
  read -r name K label mode <<<"$entry"
  run_case "$name" "$K" "$mode"
  ir_k=$ir_total
  run_case "$name" $((2 * K)) "$mode"
  ir_2k=$ir_total
  [[ -n "$keep" ]] && cp "$work/callgrind.out.$name$mode.$((2 * K))" "$keep/"
  per_eval=$(((ir_2k - ir_k) / K))
  per_pair=$((per_eval / pairs))
  printf '| %-22s | %16s | %8s | %10s |\n' "$label" "$per_eval" "$pairs" "$per_pair"
done
