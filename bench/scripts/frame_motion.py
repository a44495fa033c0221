#!/usr/bin/env python3
"""Ground-truth camera motion between consecutive depth frames of a TUM-layout folder.

For each pair of consecutive entries of depth.txt, the groundtruth.txt pose nearest in time to
each (within 20 ms), and prints the median, 95th percentile and maximum of the translation (cm)
and rotation angle (degrees) between them: how fast a sequence (or a frame-skipped copy of it,
bench/scripts/tum_every_nth.sh) moves per frame.

    bench/scripts/frame_motion.py ../shared/data/tum_fr1_xyz
"""
import bisect
import math
import statistics
import sys
from pathlib import Path


def entries(path):
    rows = []
    for number, line in enumerate(path.read_text().splitlines(), 1):
        if not line.strip() or line.startswith("#"):
            continue
        try:
            rows.append([float(v) for v in line.split()[:8]] if path.name == "groundtruth.txt"
                        else float(line.split()[0]))
        except ValueError:
            sys.exit(f"{path}:{number}: not a number in {line!r}")
    return rows


def percentile(values, q):
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(round(q * (len(ordered) - 1))))]


def main():
    if len(sys.argv) != 2:
        sys.exit(f"usage: {sys.argv[0]} TUM_FOLDER")
    folder = Path(sys.argv[1])
    for name in ("depth.txt", "groundtruth.txt"):
        if not (folder / name).is_file():
            sys.exit(f"{folder / name}: no such file (not a TUM-layout folder with ground truth)")
    stamps = entries(folder / "depth.txt")
    poses = entries(folder / "groundtruth.txt")
    times = [p[0] for p in poses]

    def pose(t):
        i = bisect.bisect_left(times, t)
        best = min((j for j in (i - 1, i) if 0 <= j < len(times)), key=lambda j: abs(times[j] - t))
        return poses[best] if abs(times[best] - t) <= 0.02 else None

    moves, turns = [], []
    for a, b in zip(stamps, stamps[1:]):
        pa, pb = pose(a), pose(b)
        if pa is None or pb is None:
            continue
        moves.append(100 * math.dist(pa[1:4], pb[1:4]))
        qa, qb = pa[4:8], pb[4:8]
        dot = abs(sum(x * y for x, y in zip(qa, qb))) / (math.hypot(*qa) * math.hypot(*qb))
        turns.append(math.degrees(2 * math.acos(min(1.0, dot))))
    if not moves:
        sys.exit(f"{folder}: no consecutive depth frames with ground truth within 20 ms")
    for label, values, unit in (("translation", moves, "cm"), ("rotation", turns, "deg")):
        print(f"{label}: median {statistics.median(values):.2f} / p95 {percentile(values, 0.95):.2f}"
              f" / max {max(values):.2f} {unit} over {len(values)} frame pairs")


if __name__ == "__main__":
    main()
