#!/usr/bin/env bash
# The best and worst design of each kernel found by dse/explore_pocl.sh (plus the fastest
# designs with the pipeline's accuracy knobs: interpolated + refined ray casting, interpolated
# ICP lookups; and the fastest race-free Combined), measured again with the current binary and
# interleaved with runs of the native CPU backend: docs/benchmarks.md's OpenCL table and the
# cpu-fast preset. Resumable like any study.
# KF_REMEASURE=combined measures only the Combined designs of dse/remeasure_combined.txt (with
# their --combined CPU baselines) into docs/dse/remeasure_combined.{csv,_compare.md}.
# KF_REMEASURE_DESIGNS=file takes the designs from that file instead of dse/remeasure_$name.txt
# (the same list measured on another machine, under another name).
set -euo pipefail
cd "$(dirname "$0")/.."
kf=${KF_BINARY:-build/knobfusion}
name=${KF_REMEASURE:-main}
suffix=$([ "$name" = main ] || echo "_$name")  # main keeps the original file names
db=out/dse/remeasure$suffix.sqlite
study=pocl-remeasure-$name
out=docs/dse/remeasure$suffix
mkdir -p out/dse docs/dse
"$kf" dse run --db "$db" --study "$study" --method list --designs "${KF_REMEASURE_DESIGNS:-dse/remeasure_$name.txt}" \
  --space dse/spaces/depth_fusion_cpu.json --space dse/spaces/raycasting_cpu.json \
  --space dse/spaces/combined_cpu.json --space dse/spaces/icp_cpu.json \
  --space dse/spaces/baseline_cpu.json --space dse/spaces/baseline_cpu_combined.json \
  --frames 100 --binary "$kf"
"$kf" dse export --db "$db" --study "$study" --csv "$out.csv"
"$kf" dse compare "$out.csv" > "${out}_compare.md"
