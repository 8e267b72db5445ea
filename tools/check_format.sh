#!/usr/bin/env bash
# Every C++ file of the tree against .clang-format (clang-format 14, Debian's
# clang-format package): exit 1 naming the files that differ, and how to fix
# them.  CTest runs it ("the tree follows .clang-format").
#   tools/check_format.sh          # check
#   tools/check_format.sh --fix    # reformat in place
set -euo pipefail
cd "$(dirname "$0")/.."
command -v clang-format >/dev/null || { echo "check_format.sh: clang-format not found (Debian: clang-format)" >&2; exit 1; }
mapfile -t files < <(find include src tests tools -name '*.cpp' -o -name '*.hpp' | sort)
if [ "${1:-}" = "--fix" ]; then
  clang-format -i --style=file "${files[@]}"
  exit 0
fi
bad=()
for f in "${files[@]}"; do
  clang-format --style=file --dry-run --Werror "$f" >/dev/null 2>&1 || bad+=("$f")
done
if [ ${#bad[@]} -gt 0 ]; then
  printf 'not formatted as .clang-format says (tools/check_format.sh --fix):\n' >&2
  printf '  %s\n' "${bad[@]}" >&2
  exit 1
fi
echo "${#files[@]} files follow .clang-format"
