#!/usr/bin/env bash
# A TUM-layout folder that holds every N-th frame of another (N times the motion per frame):
# depth.txt and rgb.txt keep every N-th entry, everything else is linked, nothing is copied.
#   bench/scripts/tum_every_nth.sh ../shared/data/tum_fr1_xyz 2 /tmp/fr1_xyz_every2
set -euo pipefail
if [[ $# -ne 3 ]]; then
  echo "usage: $0 SOURCE_FOLDER N DESTINATION" >&2
  exit 2
fi
src=$(realpath "$1") n=$2 dst=$3
[[ $n =~ ^[1-9][0-9]*$ ]] || { echo "$0: N must be a positive integer, got '$n'" >&2; exit 2; }
for list in depth.txt rgb.txt; do
  [[ -f $src/$list ]] || { echo "$0: $src/$list: no such file (not a TUM-layout folder)" >&2; exit 1; }
done
mkdir -p "$dst"
for entry in "$src"/*; do
  name=$(basename "$entry")
  [[ $name == depth.txt || $name == rgb.txt ]] || ln -sfn "$entry" "$dst/$name"
done
for list in depth.txt rgb.txt; do
  awk -v n="$n" '/^#/ { print; next } { if (k++ % n == 0) print }' "$src/$list" > "$dst/$list"
done
echo "$dst: one frame in $n of $src ($(grep -vc '^#' "$dst/depth.txt") depth frames)"
