"""Fuse a TUM RGB-D folder into a TSDF map and save its mesh.

    python examples/fuse_tum_folder.py ../shared/data/tum_fr1_xyz --frames 100 --out mesh.ply
"""
import argparse

import knobfusion as kf

parser = argparse.ArgumentParser(description=__doc__)
parser.add_argument("folder")
parser.add_argument("--frames", type=int, default=None, help="the first N frames (default all)")
parser.add_argument("--out", default="mesh.ply")
args = parser.parse_args()

data = kf.open_dataset(args.folder)
slam = kf.Pipeline(kf.Config(), data.intrinsics)
for i, frame in enumerate(data):
    if args.frames is not None and i == args.frames:
        break
    result = slam.process(frame.depth, timestamp=frame.timestamp)
    if not result.fused:
        print(f"frame {result.index}: {result.status} ({result.skipped_reason})")

slam.save_mesh(args.out)
mesh = slam.extract_mesh()
print(f"{slam.frames} frames, {len(mesh.vertices)} vertices, {len(mesh.triangles)} triangles "
      f"-> {args.out}")
if data.ground_truth is not None:
    ate = kf.eval.ate(slam.trajectory, data.ground_truth)
    print(f"ATE RMSE {ate['translation']['rmse_m'] * 100:.2f} cm")
