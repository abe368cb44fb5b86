#!/usr/bin/env bash
# Runs every covgame command on the examples and writes a manifest of the
# outputs, so two builds can be compared file by file (a refactoring must
# leave the outputs unchanged).
#
# Usage: bash scripts/snapshot-outputs.sh COVGAME OUT_DIR
#   COVGAME  the executable to run (e.g. build/bin/covgame)
#   OUT_DIR  a new directory; holds the outputs and OUT_DIR/MANIFEST
# Then: diff A/MANIFEST B/MANIFEST
#
# MANIFEST has one line per output file: its path and a SHA-256. Text files
# are hashed after scripts/normalize-numbers.py has rewritten every decimal
# number as the shortest string that round-trips to the same double, so two
# files that hold the same values written with different formats (%.17g or
# shortest round-trip) hash alike, while any change of a value shows. Wall
# times printed on stdout are masked. Binary files (PNG, MP4, GIF) are hashed
# as they are. The snapshot directory's own path is removed from text files.
set -euo pipefail

if (($# != 2)); then
  echo "usage: bash scripts/snapshot-outputs.sh COVGAME OUT_DIR" >&2
  exit 2
fi
covgame=$(realpath "$1")
out=$2
source_dir=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
if [[ -e $out ]]; then
  echo "snapshot-outputs: $out exists; give a new directory" >&2
  exit 2
fi
mkdir -p "$out"
out=$(realpath "$out")
cd "$out"
# Inputs by relative paths, so outputs that echo them do not depend on where
# the source tree is.
rm -rf inputs && mkdir inputs
cp -r "$source_dir/examples" inputs/examples
cp "$source_dir/tests/data/sweep_small.toml" inputs/examples/sweep_small.toml
sed -i 's|^base = .*|base = "paper_3v3_gamma3.toml"|' inputs/examples/sweep_small.toml
examples=inputs/examples

# run NAME ARGS...: stdout, stderr and the exit code of one invocation.
run() {
  local name=$1
  shift
  set +e
  "$covgame" "$@" >"$name.stdout" 2>"$name.stderr"
  echo $? >"$name.exit"
  set -e
}

for example in paper_3v3_gamma1 paper_3v3_gamma3 paper_3v1_sigma20 paper_3v1_sigma60; do
  run "eval_$example" eval "$examples/$example.toml"
  run "simulate_$example" simulate "$examples/$example.toml" --out "runs/$example" --quiet
done
run eval_set eval "$examples/paper_3v3_gamma3.toml" --set adversaries.sigma=60 --set agents.gain=2
run simulate_short simulate "$examples/paper_3v3_gamma3.toml" --out runs/short \
  --set simulation.t_end=50
run plot_gamma1 plot runs/paper_3v3_gamma1
run plot_sigma60 plot runs/paper_3v1_sigma60 --out figures_sigma60
run animate_gamma1 animate runs/paper_3v3_gamma1 --fps 10 --duration 2 --gif --quiet
run view_gamma1 view runs/paper_3v3_gamma1
run analyze_gamma3 analyze "$examples/paper_3v3_gamma3.toml" --out analysis/gamma3 \
  --gamma-range 0.5:5
run analyze_gamma1 analyze "$examples/paper_3v3_gamma1.toml" --out analysis/gamma1
run analyze_sigma20 analyze "$examples/paper_3v1_sigma20.toml" --out analysis/sigma20
run analyze_from_state analyze "$examples/paper_3v3_gamma3.toml" --out analysis/from_state \
  --from-state runs/paper_3v3_gamma3/summary.json --gamma-points 50
run plot_analysis plot analysis/gamma3
run reduced_a reduced --interval 0 100 --sigma 20 --gamma 0.5 --simulate-from 40 60
run reduced_b reduced --interval -1 1 --sigma 0.3 --kp 2 --ks 0.5
run sweep_small sweep "$examples/sweep_small.toml" --out sweeps/small --threads 2 \
  --quiet
run phase_small phase sweeps/small
run sweep_3v3 sweep "$examples/sweep_3v3_gamma_sigma.toml" --out sweeps/3v3 --threads 2 --quiet
run phase_3v3 phase sweeps/3v3
run reproduce reproduce --out reproduce --examples "$examples" --quiet
run bifurcate_reduced bifurcate --reduced --interval -1 1 --sigma 0.5 --gamma 0.3:2 \
  --out bifurcation/reduced
run bifurcate_3v3 bifurcate "$examples/paper_3v3_gamma3.toml" --gamma 1.0:1.3 --points 40 \
  --cycle-steps 8 --cycle-rtol 1e-7 --out bifurcation/3v3
# User errors: message and exit code.
run error_missing eval no_such_file.toml
run error_set eval "$examples/paper_3v3_gamma3.toml" --set agents.gain=-1
run error_flag simulate "$examples/paper_3v3_gamma3.toml"
run error_command frobnicate

# Wall times and per-run durations vary between runs: mask them.
find . -name '*.stdout' -o -name '*.stderr' -o -name report.md -o -name summary.txt |
  while read -r f; do
    sed -E -i 's/[0-9]+(\.[0-9]+)? ?(s|ms|runs\/s)\b/<time>/g; s/[0-9]+:[0-9]{2}(:[0-9]{2})?/<time>/g' "$f"
  done

find . -type f ! -name MANIFEST ! -path './inputs/*' | LC_ALL=C sort | while read -r f; do
  case "$f" in
    *.png | *.mp4 | *.gif) sha=$(sha256sum <"$f" | cut -d' ' -f1) ;;
    *) sha=$(sed "s|$out/||g" "$f" | python3 "$source_dir/scripts/normalize-numbers.py" | sha256sum | cut -d' ' -f1) ;;
  esac
  echo "$f $sha"
done >MANIFEST
echo "snapshot: $(wc -l <MANIFEST) files in $out/MANIFEST"
