#!/usr/bin/env bash
# Installs the Debian packages covgame needs (only those missing) and builds
# everything into build/ with CMake + Ninja, and the browser playground
# (docs/playground) into build-wasm/ with emscripten (scripts/build-wasm.sh).
#
# Usage: bash scripts/setup.sh [--packages-only]
#   --packages-only  install the missing packages and stop (no npm, no build)
# Environment: BUILD_TYPE (default Release), JOBS (default 2).
# Installing packages needs root; when all packages are present it does not.
set -euo pipefail

cd "$(dirname "${BASH_SOURCE[0]}")/.."

packages=(
  cmake ninja-build g++
  libeigen3-dev libboost-dev libboost-math-dev
  libtomlplusplus-dev nlohmann-json3-dev libcli11-dev libnanoflann-dev
  libgtest-dev libbenchmark-dev clang-format
  gnuplot-nox ffmpeg chromium nodejs auto-07p
  emscripten  # the browser playground's WebAssembly build (scripts/build-wasm.sh)
  libopenmpi-dev openmpi-bin
  pybind11-dev python3-dev python3-numpy python3-pytest python3-matplotlib
  python3-venv python3-pip python3-setuptools python3-wheel
  jupyter-nbconvert python3-nbconvert python3-ipykernel
  clang-14 libclang-rt-14-dev llvm-14  # sanitizer and fuzz builds (.ci/run, scripts/fuzz.sh)
)

missing=()
for package in "${packages[@]}"; do
  if ! dpkg -s "$package" >/dev/null 2>&1; then
    missing+=("$package")
  fi
done
# npm: Debian's package, unless npm is already there (the NodeSource nodejs
# package bundles npm and conflicts with Debian's).
if ! command -v npm >/dev/null 2>&1 && ! dpkg -s npm >/dev/null 2>&1; then
  missing+=(npm)
fi

if ((${#missing[@]} > 0)); then
  echo "setup: installing ${missing[*]}"
  if [[ $(id -u) -ne 0 ]]; then
    echo "setup: error: packages missing (${missing[*]}); run as root to install them" >&2
    exit 1
  fi
  export DEBIAN_FRONTEND=noninteractive
  apt-get update
  apt-get install -y --no-install-recommends "${missing[@]}"
fi

if [[ ${1:-} == --packages-only ]]; then
  exit 0
fi

# playwright-core for the browser test of `covgame view` (tests/browser).
if [[ ! -d tests/browser/node_modules ]]; then
  echo "setup: npm ci in tests/browser"
  (cd tests/browser && npm ci --no-audit --no-fund)
fi

cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE="${BUILD_TYPE:-Release}"
cmake --build build -j"${JOBS:-2}"

# The browser playground's engine (docs/playground/covgame.js), WebAssembly.
bash scripts/build-wasm.sh
