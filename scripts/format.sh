#!/usr/bin/env bash
# Apply .clang-format to every C++ file of the tree.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
git ls-files '*.cc' '*.h' | xargs "${1:-clang-format}" --style=file -i
