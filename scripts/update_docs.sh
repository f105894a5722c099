#!/usr/bin/env bash
# Regenerate docs/parameters/ from the deck declarations (never edit those by hand):
# one reference per study and dimension of the study registry (demfem list-studies).
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
demfem=${1:-$here/build/demfem}
references=$("$demfem" list-studies --references)
while IFS=$'\t' read -r study dim file; do
  "$demfem" print-parameters --study "$study" --dim "$dim" > "$here/docs/parameters/$file"
done <<< "$references"
echo "updated docs/parameters/"
