#!/usr/bin/env bash
# Fails, listing the files, when a tracked C++ file differs from what
# clang-format (argument 1) makes of it under the repository's .clang-format.
# Fix with: git ls-files '*.h' '*.cc' | xargs clang-format -i
set -euo pipefail
clang_format=${1:-clang-format}
bad=()
while IFS= read -r file; do
  if ! "$clang_format" --dry-run --Werror "$file" >/dev/null 2>&1; then
    bad+=("$file")
  fi
done < <(git ls-files '*.h' '*.cc' 2>/dev/null || find src include tests bench -name '*.h' -o -name '*.cc')
if ((${#bad[@]} > 0)); then
  echo "clang_format_check: ${#bad[@]} file(s) not formatted: ${bad[*]}" >&2
  echo "fix: git ls-files '*.h' '*.cc' | xargs clang-format -i" >&2
  exit 1
fi
echo "clang_format_check: every file formatted"
