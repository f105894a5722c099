#!/usr/bin/env bash
# Install what demfem needs from Debian packages (only what is missing), then
# configure and build it in Release into build/.
#
#   scripts/setup.sh            install + configure + build
#   BUILD_DIR=other scripts/setup.sh
#
# Idempotent and quiet; takes a few seconds when everything is already there.
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build_dir=${BUILD_DIR:-$here/build}

packages=(
  cmake g++ make pkg-config
  libdeal.ii-dev          # deal.II 9.4 with PETSc, p4est, MPI, HDF5
  libeigen3-dev
  libhdf5-openmpi-dev     # the HDF5 flavour deal.II is built with
  libgtest-dev
  libnlopt-dev            # the calibration's search (docs/adr/0011-nlopt.md)
  openmpi-bin             # mpiexec for the far field's two-rank test (label mpi)
  python3-matplotlib      # the figures of the studies (docs/adr/0004)
  clang-format            # the style check of the tree (test 'format')
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed'; then
    missing+=("$p")
  fi
done

if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}"
  sudo=""
  if [[ $(id -u) -ne 0 ]]; then
    command -v sudo >/dev/null || { echo "setup: run as root or install sudo" >&2; exit 1; }
    sudo=sudo
  fi
  export DEBIAN_FRONTEND=noninteractive
  $sudo apt-get update -qq
  $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

jobs=$(nproc 2>/dev/null || echo 2)
cmake -S "$here" -B "$build_dir" -DCMAKE_BUILD_TYPE=Release >/dev/null
log=$(mktemp)
trap 'rm -f "$log"' EXIT
if ! cmake --build "$build_dir" --parallel "$jobs" >"$log" 2>&1; then
  grep -vE '^\[ *[0-9]+%\]' "$log" >&2
  echo "setup: the build failed" >&2
  exit 1
fi
grep -E 'warning:' "$log" >&2 || true
echo "setup: built $build_dir/demfem"
