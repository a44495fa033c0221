"""A picture of a PLY mesh without a GPU or a display: its triangles rasterised into a z-buffer
with Lambertian shading, seen from a chosen point (or a pose of a trajectory). Meant for README
and report figures; a viewer such as MeshLab shows more.

    python -m knobfusion.mesh_render MESH.ply OUT.png [--width 960] [--view azimuth,elevation]
        [--trajectory trajectory.txt --frame N --back METRES]
"""
from __future__ import annotations

import argparse
import pathlib
import struct
import sys

import numpy as np


def read_ply(path: pathlib.Path) -> tuple[np.ndarray, np.ndarray]:
    """Vertices (N, 3) float and triangles (M, 3) int of a PLY written by knobfusion (binary
    little-endian or ASCII; x y z [nx ny nz] [red green blue] vertices, uchar-count faces)."""
    data = path.read_bytes()
    end = data.find(b"end_header\n")
    if end < 0 or not data.startswith(b"ply"):
        raise ValueError(f"{path}: not a PLY file")
    header = data[:end].decode("ascii").splitlines()
    body = data[end + len(b"end_header\n"):]
    fmt = next(l.split()[1] for l in header if l.startswith("format"))
    n_vertex = n_face = 0
    props: list[tuple[str, str]] = []
    element = None
    for line in header:
        parts = line.split()
        if parts[0] == "element":
            element = parts[1]
            if element == "vertex":
                n_vertex = int(parts[2])
            elif element == "face":
                n_face = int(parts[2])
        elif parts[0] == "property" and element == "vertex":
            props.append((parts[1], parts[2]))
    if fmt == "ascii":
        rows = body.decode("ascii").split("\n")
        verts = np.array([[float(x) for x in rows[i].split()[:3]] for i in range(n_vertex)], dtype=np.float64)
        faces = np.array([[int(x) for x in rows[n_vertex + i].split()[1:4]] for i in range(n_face)], dtype=np.int64)
        return verts, faces.reshape(-1, 3)
    np_types = {"float": "<f4", "uchar": "u1", "double": "<f8", "int": "<i4"}
    vdtype = np.dtype([(name, np_types[t]) for t, name in props])
    vertex = np.frombuffer(body, dtype=vdtype, count=n_vertex)
    verts = np.stack([vertex["x"], vertex["y"], vertex["z"]], axis=1).astype(np.float64)
    fdtype = np.dtype([("n", "u1"), ("i", "<i4", (3,))])
    faces = np.frombuffer(body, dtype=fdtype, count=n_face, offset=n_vertex * vdtype.itemsize)
    if n_face and not np.all(faces["n"] == 3):
        raise ValueError(f"{path}: only triangle faces are supported")
    return verts, faces["i"].astype(np.int64)


def camera_from_trajectory(path: pathlib.Path, index: int, back_m: float) -> tuple[np.ndarray, np.ndarray]:
    """Eye and camera axes (rows: right, down, forward in the world) of pose `index` of a TUM
    trajectory (T_W_C), moved back along its optical axis by back_m."""
    rows = [l.split() for l in path.read_text().splitlines() if l.strip() and not l.startswith("#")]
    if not rows:
        raise ValueError(f"{path}: no poses")
    tx, ty, tz, qx, qy, qz, qw = (float(x) for x in rows[min(index, len(rows) - 1)][1:8])
    q = np.array([qw, qx, qy, qz]) / np.linalg.norm([qw, qx, qy, qz])
    w, x, y, z = q
    R_W_C = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                      [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                      [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
    axes = R_W_C.T  # rows: camera x (right), y (down), z (forward) in the world
    return np.array([tx, ty, tz]) - back_m * axes[2], axes


def render(verts: np.ndarray, faces: np.ndarray, width: int, azimuth_deg: float, elevation_deg: float,
           camera: tuple[np.ndarray, np.ndarray] | None = None) -> np.ndarray:
    height = width * 3 // 4
    tri = verts[faces]
    normals = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    lengths = np.linalg.norm(normals, axis=1)
    keep = lengths > 0
    tri, normals = tri[keep], normals[keep] / lengths[keep, None]
    centre = verts.mean(axis=0)
    radius = np.percentile(np.linalg.norm(verts - centre, axis=1), 98)
    if camera is None:
        az, el = np.radians(azimuth_deg), np.radians(elevation_deg)
        # Camera looking at the centre from azimuth/elevation, y down in the image (OpenCV).
        forward = -np.array([np.cos(el) * np.sin(az), np.sin(el), np.cos(el) * np.cos(az)])
        eye = centre - forward * radius * 2.6
        right = np.cross(forward, np.array([0.0, -1.0, 0.0]))
        right /= np.linalg.norm(right)
        down = np.cross(forward, right)
        R = np.stack([right, down, forward])  # rows: camera axes in world
    else:
        eye, R = camera
        right, down, forward = R
    f = width / 1.2
    # A light above and to the left of the eye: surfaces of different orientation differ.
    light = forward - 0.6 * down - 0.4 * right
    light /= np.linalg.norm(light)
    shade = 0.15 + 0.8 * np.abs(normals @ light)
    p = (tri - eye) @ R.T  # (M, 3 corners, xyz) in the camera frame
    front = np.all(p[:, :, 2] > 1e-3, axis=1)
    p, shade = p[front], shade[front]
    uv = f * p[:, :, :2] / p[:, :, 2:3] + np.array([width / 2, height / 2])
    z = p[:, :, 2]
    lo = np.floor(uv.min(axis=1)).astype(np.int64)
    extent = np.ceil(uv.max(axis=1)).astype(np.int64) - lo
    visible = (lo[:, 0] < width) & (lo[:, 1] < height) & (lo[:, 0] + extent[:, 0] >= 0) & (lo[:, 1] + extent[:, 1] >= 0)
    uv, z, shade, lo, extent = uv[visible], z[visible], shade[visible], lo[visible], extent[visible]
    # Large on-screen triangles are clipped to the image and scanned one by one; the many small
    # ones (a voxel's size) all at once, one bounding-box offset at a time.
    big = np.any(extent > 24, axis=1)
    zbuf = np.full((height, width), np.inf)
    image = np.full((height, width), 1.0)
    for i in np.flatnonzero(big):
        x0, y0 = max(lo[i, 0], 0), max(lo[i, 1], 0)
        x1, y1 = min(lo[i, 0] + extent[i, 0], width - 1), min(lo[i, 1] + extent[i, 1], height - 1)
        if x1 < x0 or y1 < y0:
            continue
        gy, gx = np.mgrid[y0:y1 + 1, x0:x1 + 1]
        _fill(image, zbuf, gx.ravel(), gy.ravel(), uv[i][None], z[i][None], shade[i:i + 1], width, height)
    uv, z, shade, lo, extent = uv[~big], z[~big], shade[~big], lo[~big], extent[~big]
    for dy in range(int(extent[:, 1].max(initial=0)) + 1):
        for dx in range(int(extent[:, 0].max(initial=0)) + 1):
            sel = np.flatnonzero((dx <= extent[:, 0]) & (dy <= extent[:, 1]))
            _fill(image, zbuf, lo[sel, 0] + dx, lo[sel, 1] + dy, uv[sel], z[sel], shade[sel], width, height)
    return image


def _fill(image, zbuf, px, py, uv, z, shade, width, height):
    """Writes triangle k's shade at pixel (px[i], py[i]) where that pixel centre lies inside it and
    in front of the z-buffer; k = i when len(uv) == len(px), else the single triangle uv[0]."""
    index = np.arange(len(px)) if len(uv) == len(px) else np.zeros(len(px), dtype=np.int64)
    a, b, c = uv[index, 0], uv[index, 1], uv[index, 2]
    area = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])
    cx, cy = px + 0.5, py + 0.5
    with np.errstate(divide="ignore", invalid="ignore"):
        w0 = ((b[:, 0] - cx) * (c[:, 1] - cy) - (b[:, 1] - cy) * (c[:, 0] - cx)) / area
        w1 = ((c[:, 0] - cx) * (a[:, 1] - cy) - (c[:, 1] - cy) * (a[:, 0] - cx)) / area
        w2 = 1 - w0 - w1
        hit = (np.abs(area) > 1e-12) & (w0 >= 0) & (w1 >= 0) & (w2 >= 0) & (px >= 0) & (px < width) & (py >= 0) & (py < height)
        if not np.any(hit):
            return
        zz = (w0 * z[index, 0] + w1 * z[index, 1] + w2 * z[index, 2])[hit]
    px, py, ss = px[hit], py[hit], shade[index][hit]
    order = np.argsort(-zz)  # far first: the nearest triangle of a pixel is written last
    px, py, zz, ss = px[order], py[order], zz[order], ss[order]
    nearer = zz < zbuf[py, px]
    zbuf[py[nearer], px[nearer]] = zz[nearer]
    image[py[nearer], px[nearer]] = ss[nearer]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("mesh", type=pathlib.Path)
    parser.add_argument("out", type=pathlib.Path)
    parser.add_argument("--width", type=int, default=960)
    parser.add_argument("--view", default="200,-35", help="azimuth,elevation in degrees")
    parser.add_argument("--trajectory", type=pathlib.Path, help="view from a pose of this TUM trajectory instead")
    parser.add_argument("--frame", type=int, default=0, help="which pose of --trajectory")
    parser.add_argument("--back", type=float, default=0.5, help="metres behind that pose")
    args = parser.parse_args(argv)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    try:
        verts, faces = read_ply(args.mesh)
    except (OSError, ValueError, struct.error) as e:
        print(f"mesh_render: {e}", file=sys.stderr)
        return 1
    if len(faces) == 0:
        print(f"mesh_render: {args.mesh}: no triangles", file=sys.stderr)
        return 1
    azimuth, elevation = (float(x) for x in args.view.split(","))
    camera = camera_from_trajectory(args.trajectory, args.frame, args.back) if args.trajectory else None
    plt.imsave(args.out, render(verts, faces, args.width, azimuth, elevation, camera), cmap="gray", vmin=0, vmax=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
