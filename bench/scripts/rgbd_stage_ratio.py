#!/usr/bin/env python3
"""The RGB-D tracker's track-stage time against the depth-only tracker's, side by side.

Runs `knobfusion run` on one sequence with --track depth and --track rgbd (and --track rgbd with
each --variant's extra flags), interleaved (depth rgbd [variants] depth rgbd ...), and prints
each run's mean track-stage time from report.json, the per-pair ratios to the depth run of the
same round and their medians. A run with `--rgb-reference model` also reads the model's colour
once per frame (its "model_color" stage), which counts as tracking time here; its share is
printed too (the stage's time over the same round's depth-only track stage). All runs load
colour (--color), so they see the same frames. Colour with timestamps of its own (TUM) is
resampled at its depth's instant in every run, the depth-only one included (its map's colour
uses it), in the "color_time" stage; the ratio with that stage added to the RGB-D run's
tracking time (as for a depth-only run without --color) is printed too.

    bench/scripts/rgbd_stage_ratio.py [--binary build/knobfusion] [--pairs 5] [--frames 300]
                              [--variant "--rgb-first-level 1" ...] [DATASET]
"""
import argparse
import json
import shlex
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path


def stage_ms(binary, dataset, frames, flags, out):
    """(track + model_color, model_color, color_time) mean ms of one run."""
    cmd = [binary, "run", dataset, "--out", out, "--no-mesh", "-q", "--previews", "0",
           "--color"] + flags
    if frames:
        cmd += ["--frames", str(frames)]
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    stages = json.loads((Path(out) / "report.json").read_text())["stages"]
    color_ms = stages.get("model_color", {}).get("mean_ms", 0.0)
    time_ms = stages.get("color_time", {}).get("mean_ms", 0.0)
    return stages["track"]["mean_ms"] + color_ms, color_ms, time_ms


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("dataset", nargs="?", default="../shared/data/tum_fr1_xyz")
    parser.add_argument("--binary", default="build/knobfusion")
    parser.add_argument("--pairs", type=int, default=5)
    parser.add_argument("--frames", type=int, default=300)
    parser.add_argument("--variant", action="append", default=[],
                        help="extra flags for a further --track rgbd run in every round")
    args = parser.parse_args()
    runs = {"rgbd": ["--track", "rgbd"]}
    for variant in args.variant:
        runs[f"rgbd {variant}"] = ["--track", "rgbd"] + shlex.split(variant)
    ratios = {name: [] for name in runs}
    color_shares = {name: [] for name in runs}
    with_time = {name: [] for name in runs}
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(args.pairs):
            depth, _, _ = stage_ms(args.binary, args.dataset, args.frames, ["--track", "depth"],
                                f"{tmp}/run")
            line = [f"round {i + 1}: depth {depth:.2f} ms"]
            for name, flags in runs.items():
                ms, color_ms, time_ms = stage_ms(args.binary, args.dataset, args.frames, flags,
                                                 f"{tmp}/run")
                ratios[name].append(ms / depth)
                with_time[name].append((ms + time_ms) / depth)
                text = f"{name} {ms:.2f} ms (ratio {ms / depth:.3f})"
                if color_ms > 0:
                    color_shares[name].append(color_ms / depth)
                    text += f" of which model_color {color_ms:.2f} ms ({color_ms / depth:.3f})"
                if time_ms > 0:
                    text += f", color_time {time_ms:.2f} ms"
                line.append(text)
            print(", ".join(line), flush=True)
    for name, values in ratios.items():
        print(f"{name}: median ratio {statistics.median(values):.3f} (min {min(values):.3f}, "
              f"max {max(values):.3f}, {len(values)} pairs)")
        if with_time[name] != values:
            print(f"{name}: with color_time, median ratio {statistics.median(with_time[name]):.3f} "
                  f"(min {min(with_time[name]):.3f}, max {max(with_time[name]):.3f})")
        shares = color_shares[name]
        if shares:
            print(f"{name}: model_color / depth track median {statistics.median(shares):.3f} "
                  f"(min {min(shares):.3f}, max {max(shares):.3f})")


if __name__ == "__main__":
    sys.exit(main())
