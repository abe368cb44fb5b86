#!/usr/bin/env bash
# covgame as a dependency of another CMake project:
#  1. `cmake --install` into a staging prefix, then a consumer project
#     (tests/package/consumer) finds it with find_package(covgame 0.1),
#     builds and runs;
#  2. a project that adds covgame with add_subdirectory configures without
#     covgame's tests and benchmarks and gets the covgame::covgame target.
#     Configured only here, since building the library a second time would
#     double the build; the sanitizer job (scripts/sanitize.sh) builds its
#     whole tree through the same project and runs its consumer there.
# Usage: package_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$(realpath "$1")
source_dir=$(realpath "$2")
work="$build/package-test"
rm -rf "$work"
mkdir -p "$work"

cmake --install "$build" --prefix "$work/stage" >"$work/install.log"
cmake -S "$source_dir/tests/package/consumer" -B "$work/consumer" -G Ninja \
  -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="$work/stage" >"$work/consumer.log"
cmake --build "$work/consumer" >>"$work/consumer.log"
"$work/consumer/consumer"

# A version the package does not provide is refused.
mkdir -p "$work/too_new"
cat >"$work/too_new/CMakeLists.txt" <<'CMAKE'
cmake_minimum_required(VERSION 3.25)
project(too_new LANGUAGES CXX)
find_package(covgame 1.0 REQUIRED)
CMAKE
if cmake -S "$work/too_new" -B "$work/too_new/build" -G Ninja \
  -DCMAKE_PREFIX_PATH="$work/stage" >"$work/too_new.log" 2>&1; then
  echo "package_test: find_package(covgame 1.0) succeeded against version 0.1" >&2
  exit 1
fi

cmake -S "$source_dir/tests/package/subproject" -B "$work/subproject" -G Ninja \
  -DCOVGAME_SOURCE_DIR="$source_dir" >"$work/subproject.log"
targets=$(ninja -C "$work/subproject" -t targets all)
if grep -Eq '^[a-z_]+_(test|bench):' <<<"$targets"; then
  echo "package_test: add_subdirectory(covgame) built covgame's tests or benchmarks:" >&2
  grep -E '^[a-z_]+_(test|bench):' <<<"$targets" | head -5 >&2
  exit 1
fi
grep -q '^consumer:' <<<"$targets"
echo "package_test: find_package and add_subdirectory consumers OK"
