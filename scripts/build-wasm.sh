#!/usr/bin/env bash
# Builds the browser playground's engine: the library sources it needs and the
# bindings of wasm/ compiled to WebAssembly with emscripten (Debian package
# `emscripten`), into one self-contained file docs/playground/covgame.js (the
# .wasm is embedded), next to the page that loads it.
#
# Usage: bash scripts/build-wasm.sh [BUILD_DIR]   (default build-wasm)
# Environment: JOBS (default 2).
# The build is incremental (CMake + Ninja in BUILD_DIR); the page and the
# module work from file:// and from any static host, with no other file.
set -euo pipefail

cd "$(dirname "${BASH_SOURCE[0]}")/.."
build_dir=${1:-build-wasm}

for tool in emcmake em++ node; do
  if ! command -v "$tool" >/dev/null 2>&1; then
    echo "build-wasm: error: $tool not found; run scripts/setup.sh or apt-get install emscripten nodejs" >&2
    exit 1
  fi
done
# emscripten's JavaScript optimizer runs under node and needs Debian's
# node-acorn, which a node that is not Debian's own does not search.
export NODE_PATH=${NODE_PATH:+$NODE_PATH:}/usr/share/nodejs
# Debian's emscripten ships its system libraries prebuilt in a frozen cache;
# should a setup need a writable one, it stays inside the build directory.
if [[ -n ${EM_CACHE:-} ]]; then
  mkdir -p "$EM_CACHE"
fi

start=$(date +%s)
emcmake cmake -S wasm -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build_dir" -j"${JOBS:-2}"
cp "$build_dir/covgame.js" docs/playground/covgame.js
# The page's presets: the paper's scenarios from examples/, as a script (a
# page opened from file:// cannot fetch files).
node - docs/playground/presets.js <<'JS'
const fs = require("fs");
const presets = [
  ["paper_3v3_gamma1.toml", "Paper 3 vs 3, γ = 1 (chase-evasion cycle)"],
  ["paper_3v3_gamma3.toml", "Paper 3 vs 3, γ = 3 (converges)"],
  ["paper_3v1_sigma20.toml", "Paper 3 vs 1, σ = 20"],
  ["paper_3v1_sigma60.toml", "Paper 3 vs 1, σ = 60"],
].map(([file, label]) => ({ file, label, text: fs.readFileSync("examples/" + file, "utf8") }));
fs.writeFileSync(process.argv[2],
  "// Written by scripts/build-wasm.sh from examples/*.toml; do not edit.\n" +
  "window.COVGAME_PRESETS = " + JSON.stringify(presets, null, 1) + ";\n");
JS
echo "build-wasm: docs/playground/covgame.js and presets.js ($(wc -c <docs/playground/covgame.js) bytes) in $(($(date +%s) - start)) s"
