"""Sweep the Ray Casting kernel's knobs on an OpenCL device (PoCL here) and plot the Pareto
front of stage time against tracking error.

    python examples/knob_sweep.py --frames 15 --out pareto.png
"""
import argparse

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import knobfusion as kf  # noqa: E402
from knobfusion.analysis.pareto import nondominated_mask  # noqa: E402

parser = argparse.ArgumentParser(description=__doc__)
parser.add_argument("--frames", type=int, default=15)
parser.add_argument("--out", default="pareto.png")
args = parser.parse_args()

data = kf.open_dataset(f"synthetic:frames={args.frames}")
designs = [f"use_wi={w},index_cache={c},ray_vector={v}" for w in (0, 1) for c in (0, 1)
           for v in (1, 8) if w == 1 or v == 1]
ms, ate = [], []
for design in designs:
    slam = kf.Pipeline(None, data.intrinsics, backend="opencl", knobs={"raycast": design})
    times = [slam.process(f.depth, timestamp=f.timestamp).stage_ms.get("raycast", np.nan)
             for f in data]
    ms.append(np.nanmedian(times[1:]))
    ate.append(kf.eval.ate(slam.trajectory, data.ground_truth)["translation"]["rmse_m"] * 1000)
    print(f"{design}: {ms[-1]:.2f} ms, ATE {ate[-1]:.3f} mm")

front = nondominated_mask(np.column_stack([ms, ate]), ["min", "min"])
plt.scatter(ms, ate, c=["r" if f else "grey" for f in front])
plt.xlabel("ray casting (ms, median)")
plt.ylabel("ATE RMSE (mm)")
plt.savefig(args.out, dpi=100)
print(f"{int(front.sum())} of {len(designs)} designs on the Pareto front -> {args.out}")
