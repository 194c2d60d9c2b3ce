#!/usr/bin/env bash
# Fails (and lists the files) when a C++ file of the repository differs from .clang-format.
#   scripts/check_format.sh        check
#   scripts/check_format.sh --fix  reformat in place
set -euo pipefail
cd "$(dirname "$0")/.."
format=$(command -v clang-format-14 || command -v clang-format)
mapfile -t files < <(git ls-files '*.cpp' '*.cc' '*.h' '*.inc' | grep -v '^fuzz/seeds/')
if [ "${1:-}" = "--fix" ]; then
  "$format" -i "${files[@]}"
  exit 0
fi
if ! "$format" --dry-run --Werror "${files[@]}" 2> /tmp/semcage-format.$$; then
  grep -oE '^[^:]+\.(cpp|cc|h|inc)' /tmp/semcage-format.$$ | sort -u | sed 's/^/not formatted: /' >&2
  rm -f /tmp/semcage-format.$$
  echo "run scripts/check_format.sh --fix (clang-format, .clang-format)" >&2
  exit 1
fi
rm -f /tmp/semcage-format.$$
echo "format: ${#files[@]} files match .clang-format"
