#!/usr/bin/env bash
# A 2-rank MPI sweep on localhost must write a results.csv byte-identical to
# the threaded sweep's: for SWEEP.toml, and for a small task = "reduced"
# (1-D game) sweep written here.
# Usage: sweep_mpi_test.sh COVGAME MPIEXEC SWEEP.toml
set -euo pipefail
covgame=$1
mpiexec=$2
sweep=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

cat >"$work/reduced.toml" <<'END'
task = "reduced"
[set]
simulation.t_end = 300.0
[grid]
epsilon = [0.8, 2.0, 3.0]
gamma = [0.3, 1.5]
END

check() {
  local file=$1 name=$2
  "$covgame" sweep "$file" --out "$work/$name-threads" --threads 2 --quiet
  # --allow-run-as-root: CI containers run as root; --oversubscribe: the
  # master rank only hands out work, so 2 ranks fit on 1 core.
  "$mpiexec" --allow-run-as-root --oversubscribe -np 2 \
    "$covgame" sweep "$file" --out "$work/$name-mpi" --quiet

  if ! cmp -s "$work/$name-threads/results.csv" "$work/$name-mpi/results.csv"; then
    echo "sweep_mpi_test: $name: MPI and threaded results differ:" >&2
    diff "$work/$name-threads/results.csv" "$work/$name-mpi/results.csv" >&2 || true
    exit 1
  fi
  local rows expected
  rows=$(($(wc -l <"$work/$name-mpi/results.csv") - 1))
  expected=$(($(grep -c . "$work/$name-threads/results.csv") - 1))
  if [[ $rows -lt 1 || $rows -ne $expected ]]; then
    echo "sweep_mpi_test: $name: expected rows, got $rows" >&2
    exit 1
  fi
  echo "sweep_mpi_test: $name: $rows rows identical"
}

check "$sweep" planar
check "$work/reduced.toml" reduced
