#!/usr/bin/env bash
# The best and worst design of each kernel found by dse/explore_pocl.sh (plus the fastest
# designs with the pipeline's accuracy knobs: interpolated + refined ray casting, interpolated
# ICP lookups; and the fastest race-free Combined), measured again with the current binary and
# interleaved with runs of the native CPU backend: docs/benchmarks.md's OpenCL table and the
# cpu-fast preset. Resumable like any study.
set -euo pipefail
cd "$(dirname "$0")/.."
kf=${KF_BINARY:-build/knobfusion}
db=out/dse/remeasure.sqlite
mkdir -p out/dse docs/dse
"$kf" dse run --db "$db" --study pocl-remeasure-main --method list --designs dse/remeasure_main.txt \
  --space dse/spaces/depth_fusion_cpu.json --space dse/spaces/raycasting_cpu.json \
  --space dse/spaces/combined_cpu.json --space dse/spaces/icp_cpu.json \
  --space dse/spaces/baseline_cpu.json --space dse/spaces/baseline_cpu_combined.json \
  --frames 100 --binary "$kf"
"$kf" dse export --db "$db" --study pocl-remeasure-main --csv docs/dse/remeasure.csv
"$kf" dse compare docs/dse/remeasure.csv > docs/dse/remeasure_compare.md
