#!/usr/bin/env bash
# Fail if a C++ file of the tree differs from what .clang-format makes of it.
#   scripts/check_format.sh [CLANG_FORMAT]      (scripts/format.sh applies the style)
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
clang_format=${1:-clang-format}
cd "$here"
if git rev-parse --is-inside-work-tree >/dev/null 2>&1; then
  mapfile -t files < <(git ls-files '*.cc' '*.h')
else
  mapfile -t files < <(find dem fem coupling studies tests bench -name '*.cc' -o -name '*.h' | sort)
fi
bad=()
for f in "${files[@]}"; do
  [[ -f $f ]] || continue
  if ! "$clang_format" --style=file --dry-run --Werror "$f" >/dev/null 2>&1; then
    bad+=("$f")
  fi
done
if ((${#bad[@]})); then
  echo "not formatted with .clang-format (run scripts/format.sh): ${bad[*]}" >&2
  exit 1
fi
echo "${#files[@]} files formatted"
