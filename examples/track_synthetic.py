"""Track a synthetic sequence (exact ground truth) and plot the trajectory against it.

    python examples/track_synthetic.py --frames 60 --out trajectory.png
"""
import argparse

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import knobfusion as kf  # noqa: E402

parser = argparse.ArgumentParser(description=__doc__)
parser.add_argument("--frames", type=int, default=60)
parser.add_argument("--out", default="trajectory.png")
args = parser.parse_args()

data = kf.open_dataset(f"synthetic:trajectory=orbit,frames={args.frames}")
slam = kf.Pipeline(kf.Config(), data.intrinsics)
for frame in data:
    slam.process(frame.depth, timestamp=frame.timestamp)

estimate, truth = slam.trajectory, data.ground_truth
ate = kf.eval.ate(estimate, truth)
fig, ax = plt.subplots(figsize=(5, 5))
ax.plot(truth.poses[:, 0, 3], truth.poses[:, 2, 3], "k-", label="ground truth")
ax.plot(estimate.poses[:, 0, 3], estimate.poses[:, 2, 3], "r--", label="knobfusion")
ax.set(xlabel="x (m)", ylabel="z (m)", aspect="equal",
       title=f"ATE RMSE {ate['translation']['rmse_m'] * 1000:.2f} mm")
ax.legend()
fig.savefig(args.out, dpi=100)
print(f"ATE RMSE {ate['translation']['rmse_m'] * 1000:.3f} mm -> {args.out}")
