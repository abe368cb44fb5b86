#!/usr/bin/env bash
# Builds covgame (scripts/setup.sh) and runs the whole test suite.
# Usage: bash scripts/run-tests.sh
set -euo pipefail

cd "$(dirname "${BASH_SOURCE[0]}")/.."
bash scripts/setup.sh
ctest --test-dir build --output-on-failure -j2
