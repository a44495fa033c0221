#!/usr/bin/env bash
# The PoCL exploration of docs/dse/: measures 140 Latin-hypercube designs of each of our CPU
# spaces (all 96 Ray Casting designs) and the CPU-backend references, 100 frames of TUM fr1/xyz
# at 320x240 each, into out/dse/pocl.sqlite; then exports the table, analyses it and compares
# the best designs with the CPU backend. Resumable: run it again after an interruption.
# Takes hours on a 2-core machine (5-60 s a design). KF_DSE_SKIP_RUN=1 only redoes the
# export and the analysis from the store.
set -euo pipefail
cd "$(dirname "$0")/.."
kf=${KF_BINARY:-build/knobfusion}
db=out/dse/pocl.sqlite
mkdir -p out/dse docs/dse
if [ -z "${KF_DSE_SKIP_RUN:-}" ]; then
  "$kf" dse run --db "$db" --study pocl-fr1xyz-100 \
    --space dse/spaces/depth_fusion_cpu.json --space dse/spaces/raycasting_cpu.json \
    --space dse/spaces/combined_cpu.json --space dse/spaces/icp_cpu.json \
    --space dse/spaces/baseline_cpu.json --space dse/spaces/baseline_cpu_combined.json \
    --method lhs -n 140 --seed 1 --frames 100 --csv out/dse/pocl.csv --binary "$kf"
fi
"$kf" dse export --db "$db" --study pocl-fr1xyz-100 --csv docs/dse/results.csv \
  --sqlite docs/dse/results.sqlite
"$kf" analyze docs/dse/results.csv --out docs/dse/report
"$kf" dse compare docs/dse/results.csv > docs/dse/compare.md
