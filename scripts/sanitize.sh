#!/usr/bin/env bash
# The DEM core's unit tests under AddressSanitizer and UndefinedBehaviorSanitizer
# (docs/adr/0010): build/ stays as it is; the instrumented build goes to
# build-sanitize/ (or BUILD_DIR). Any report fails the run.
#
#   scripts/sanitize.sh              configure, build dem_tests, run them
#   scripts/sanitize.sh FILTER       only the tests matching the gtest FILTER
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build_dir=${BUILD_DIR:-$here/build-sanitize}
flags="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer"

cmake -S "$here" -B "$build_dir" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DDEMFEM_NATIVE=OFF \
  -DDEMFEM_BUILD_BENCH=OFF -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_EXE_LINKER_FLAGS="$flags" \
  -DCMAKE_SHARED_LINKER_FLAGS="$flags" >/dev/null
cmake --build "$build_dir" --target dem_tests -j"$(nproc)"

# Leaks count; a report stops the test with an error exit.
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=0:halt_on_error=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
export OMP_WAIT_POLICY=PASSIVE
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cd "$build_dir/tests"
TMPDIR=$tmp ./dem_tests --gtest_filter="${1:-*}" --gtest_brief=1
