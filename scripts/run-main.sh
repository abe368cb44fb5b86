#!/usr/bin/env bash
# Builds covgame (scripts/setup.sh) and runs the paper's 3-vs-3 simulation with
# gain ratio gamma = 3; outputs go to out/paper_3v3_gamma3/.
# Usage: bash scripts/run-main.sh
set -euo pipefail

cd "$(dirname "${BASH_SOURCE[0]}")/.."
bash scripts/setup.sh
build/bin/covgame simulate examples/paper_3v3_gamma3.toml --out out/paper_3v3_gamma3
