#!/usr/bin/env bash
# A 2-rank MPI sweep on localhost must write a results.csv byte-identical to
# the threaded sweep's.
# Usage: sweep_mpi_test.sh COVGAME MPIEXEC SWEEP.toml
set -euo pipefail
covgame=$1
mpiexec=$2
sweep=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

"$covgame" sweep "$sweep" --out "$work/threads" --threads 2 --quiet
# --allow-run-as-root: CI containers run as root; --oversubscribe: the
# master rank only hands out work, so 2 ranks fit on 1 core.
"$mpiexec" --allow-run-as-root --oversubscribe -np 2 \
  "$covgame" sweep "$sweep" --out "$work/mpi" --quiet

if ! cmp -s "$work/threads/results.csv" "$work/mpi/results.csv"; then
  echo "sweep_mpi_test: MPI and threaded results differ:" >&2
  diff "$work/threads/results.csv" "$work/mpi/results.csv" >&2 || true
  exit 1
fi
rows=$(($(wc -l <"$work/mpi/results.csv") - 1))
expected=$(($(grep -c . "$work/threads/results.csv") - 1))
if [[ $rows -lt 1 || $rows -ne $expected ]]; then
  echo "sweep_mpi_test: expected rows, got $rows" >&2
  exit 1
fi
echo "sweep_mpi_test: $rows rows identical"
