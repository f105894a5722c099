#!/usr/bin/env bash
# The identification calibration as one MPI job of two ranks (each running its
# share of every batch, one process each) and as one process: the same points,
# the same results, the same best point.
#   calibration_two_ranks.sh DEMFEM MPIEXEC DECK_FOLDER
set -euo pipefail
demfem=$1 mpiexec=$2 decks=$3
work=$(mktemp -d "${TMPDIR:-/tmp}/demfem_calibration_ranks.XXXXXX")
trap 'rm -rf "$work"' EXIT
for run in ranks one; do
  mkdir -p "$work/$run"
  cp "$decks"/*.prm "$work/$run/"
  sed -i 's/^  set processes        = 2$/  set processes        = 1/' "$work/$run/identify.prm"
  grep -q '^  set processes        = 1$' "$work/$run/identify.prm"
done
"$mpiexec" -n 2 --oversubscribe "$demfem" calibrate --quiet "$work/ranks/identify.prm"
"$demfem" calibrate --quiet "$work/one/identify.prm"
# The tables less their first line (it names the deck's folder).
diff <(tail -n +2 "$work/ranks/results/identify/calibration.csv") \
     <(tail -n +2 "$work/one/results/identify/calibration.csv")
for key in '"best point"' '"best modulus"' '"best ratio"' '"best friction"' '"every target met"'; do
  a=$(grep "$key" "$work/ranks/results/identify/summary.json")
  b=$(grep "$key" "$work/one/results/identify/summary.json")
  [ "$a" = "$b" ] || { echo "calibration_two_ranks: $key differs: '$a' and '$b'" >&2; exit 1; }
done
# The search went past the design (a table of more than its 8 points x 1 run).
runs=$(grep -o '"runs": [0-9]*' "$work/ranks/results/identify/summary.json" | grep -o '[0-9]*$')
[ "$runs" -ge 10 ] || { echo "calibration_two_ranks: only $runs runs" >&2; exit 1; }
echo "calibration_two_ranks: the two-rank calibration went through the same $runs runs to the same point"
