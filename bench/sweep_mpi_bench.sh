#!/usr/bin/env bash
# Sweep throughput of `covgame sweep` with threads and with MPI ranks, on the
# sweep of BM_Sweep3v3Analyze (bench/sweep_bench.cc): 16 runs of
# examples/phase_3v3.toml's settings (paper 3v3, task analyze). Prints the
# median runs/s over REPEATS sweeps for --threads 1, --threads 2, and
# mpirun -np 2 and -np 3 (rank 0 only hands out runs, so -np K has K - 1
# computing ranks).
# Usage: bench/sweep_mpi_bench.sh COVGAME [REPEATS=5] [MPIEXEC=mpirun]
set -euo pipefail
covgame=$(realpath "$1")
repeats=${2:-5}
mpiexec=${3:-mpirun}
examples=$(cd "$(dirname "$0")/../examples" && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

cat >"$work/sweep.toml" <<EOF
base = "$examples/paper_3v3_gamma1.toml"
task = "analyze"
[set]
simulation.t_end = 600.0
simulation.converge_tol = 1e-6
[grid]
adversaries.sigma = [10.0, 18.181818181818183, 26.363636363636363, 34.54545454545455]
agents.gain = [0.25, 1.2727272727272727, 2.2954545454545454, 3.3181818181818183]
EOF

# runs/s of one sweep, from the summary line "wall time: X s (Y runs/s)".
# Arguments: the launcher prefix (may be empty), then "--", then sweep options.
rate() {
  local prefix=()
  while [[ $1 != -- ]]; do prefix+=("$1"); shift; done
  shift
  rm -rf "$work/out"
  "${prefix[@]}" "$covgame" sweep "$work/sweep.toml" --out "$work/out" "$@" 2>/dev/null |
    sed -n 's/.*(\([0-9.]*\) runs\/s).*/\1/p'
}

median() { sort -g | awk '{v[NR] = $1} END {print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2}'; }

report() {
  local label=$1
  shift
  local rates=()
  for ((k = 0; k < repeats; ++k)); do rates+=("$(rate "$@")"); done
  printf '%-34s median %s runs/s  (%s)\n' "$label" \
    "$(printf '%s\n' "${rates[@]}" | median)" "${rates[*]}"
}

mpi=("$mpiexec" --allow-run-as-root --oversubscribe)
echo "16 runs per sweep, $repeats sweeps each; load before: $(cut -d' ' -f1-3 /proc/loadavg)"
report "--threads 1" -- --threads 1
report "--threads 2" -- --threads 2
report "mpirun -np 2 (1 computing rank)" "${mpi[@]}" -np 2 -- 
report "mpirun -np 3 (2 computing ranks)" "${mpi[@]}" -np 3 --
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
