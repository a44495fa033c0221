#!/usr/bin/env python3
"""The RGB-D tracker's track-stage time against the depth-only tracker's, side by side.

Runs `knobfusion run` on one sequence with --track depth and --track rgbd, interleaved
(depth rgbd depth rgbd ...), and prints each run's mean track-stage time from report.json, the
per-pair ratios and their median. Both runs load colour (--color), so they see the same frames.

    bench/rgbd_stage_ratio.py [--binary build/knobfusion] [--pairs 5] [--frames 300] [DATASET]
"""
import argparse
import json
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path


def track_ms(binary, dataset, frames, mode, out):
    cmd = [binary, "run", dataset, "--out", out, "--no-mesh", "-q", "--previews", "0",
           "--color", "--track", mode]
    if frames:
        cmd += ["--frames", str(frames)]
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    report = json.loads((Path(out) / "report.json").read_text())
    return report["stages"]["track"]["mean_ms"]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("dataset", nargs="?", default="../shared/data/tum_fr1_xyz")
    parser.add_argument("--binary", default="build/knobfusion")
    parser.add_argument("--pairs", type=int, default=5)
    parser.add_argument("--frames", type=int, default=300)
    args = parser.parse_args()
    ratios = []
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(args.pairs):
            depth = track_ms(args.binary, args.dataset, args.frames, "depth", f"{tmp}/depth")
            rgbd = track_ms(args.binary, args.dataset, args.frames, "rgbd", f"{tmp}/rgbd")
            ratios.append(rgbd / depth)
            print(f"pair {i + 1}: depth {depth:.2f} ms, rgbd {rgbd:.2f} ms, ratio {rgbd / depth:.3f}")
    print(f"median ratio {statistics.median(ratios):.3f} (min {min(ratios):.3f}, "
          f"max {max(ratios):.3f}, {len(ratios)} pairs)")


if __name__ == "__main__":
    sys.exit(main())
