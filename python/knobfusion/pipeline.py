"""The SLAM pipeline fed from numpy: track, fuse, ray cast, one frame at a time."""
from __future__ import annotations

import json
import threading
from dataclasses import dataclass, field
from typing import Mapping, NamedTuple

import numpy as np

from ._native import core
from .config import Config, Intrinsics

BACKENDS = ("cpu", "opencl")
KERNELS = ("fusion", "raycast", "combined", "icp")
TUM_DEPTH_SCALE_M = 1.0 / 5000.0  # TUM RGB-D's 16-bit depth: 5000 units per metre


@dataclass(frozen=True)
class FrameResult:
    """What the pipeline made of one frame. T_W_C: the camera-to-world pose (4x4 float64)."""
    index: int
    timestamp: float
    T_W_C: np.ndarray
    tracked: bool  # pose estimated (or given) and trusted
    fused: bool
    skipped_reason: str  # why the frame was not fused; empty when it was
    tracking_ok: bool
    tracking_failure: str
    inlier_ratio: float
    residual_rms_m: float
    icp_iterations: int
    valid_pixels: int
    invalid_readings: int  # NaN, inf or negative depths in the input (dropped)
    dropped_blocks: int  # voxel blocks not allocated because the map was full
    icp_condition: float  # eigenvalue ratio of the depth-only system at the estimate
    depth_degenerate: bool  # icp_condition below icp.degenerate_condition (a wall, a corridor)
    photometric_terms: int  # of the finest RGB-D solve (icp.use_color); 0 on depth alone
    stage_ms: dict = field(default_factory=dict)  # milliseconds per stage that ran

    @property
    def status(self) -> str:
        """"fused", "lost" (tracking failed) or "skipped" (see skipped_reason)."""
        if self.fused:
            return "fused"
        return "lost" if self.tracking_failure else "skipped"


@dataclass(frozen=True)
class Trajectory:
    """Poses T_W_C (N, 4, 4) float64 at timestamps (N,) float64 seconds."""
    timestamps: np.ndarray
    poses: np.ndarray

    def __len__(self) -> int:
        return len(self.timestamps)

    def save_tum(self, path) -> None:
        """The TUM benchmark's text format (timestamp tx ty tz qx qy qz qw), as
        `knobfusion run` writes trajectory.txt."""
        core.write_tum_trajectory(str(path), np.ascontiguousarray(self.timestamps, np.float64),
                                  np.ascontiguousarray(self.poses, np.float64))

    @classmethod
    def load_tum(cls, path) -> "Trajectory":
        """A TUM-format trajectory file (ground truth or estimate); ValueError naming the file
        and line of a bad one."""
        return cls(*core.read_tum_trajectory(str(path)))


class Mesh(NamedTuple):
    vertices: np.ndarray  # (N, 3) float32, metres, world frame
    triangles: np.ndarray  # (M, 3) int32, counter-clockwise seen from free space
    normals: np.ndarray | None  # (N, 3) float32
    colors: np.ndarray | None  # (N, 3) uint8 (maps fused with colour)


def as_intrinsics(intrinsics) -> Intrinsics:
    if isinstance(intrinsics, Intrinsics):
        return intrinsics
    if isinstance(intrinsics, Mapping):
        try:
            return Intrinsics(**{k: intrinsics[k] for k in
                                 ("width", "height", "fx", "fy", "cx", "cy")})
        except KeyError as e:
            raise ValueError(f"intrinsics: missing {e}") from None
    raise TypeError(f"intrinsics: expected knobfusion.Intrinsics or a mapping with width, "
                    f"height, fx, fy, cx, cy; got {type(intrinsics).__name__}")


def _array(value, name: str) -> np.ndarray:
    if not isinstance(value, np.ndarray):
        raise TypeError(f"{name}: expected a numpy array, got {type(value).__name__}")
    return value


class Pipeline:
    """One SLAM session: Pipeline(config, intrinsics, backend="cpu"|"opencl", device=,
    preset=, knobs={"fusion": "xyz_loop=wi,..."}, combined=).

    process() takes the frames in order. A pipeline is used from one thread at a time (a call
    while another thread is inside one raises RuntimeError); several pipelines run in parallel,
    each frame's work done without the GIL.
    """

    def __init__(self, config: Config | Mapping | None = None, intrinsics=None, *,
                 backend: str | None = None, device: str | None = None,
                 preset: str | None = None, knobs: Mapping[str, str] | None = None,
                 combined: bool | None = None, depth_scale_m: float = TUM_DEPTH_SCALE_M):
        if intrinsics is None:
            raise TypeError("intrinsics: required (knobfusion.Intrinsics, or a dataset's "
                            ".intrinsics)")
        if config is None:
            config = Config()
        elif not isinstance(config, Config):
            config = Config(config)
        settings = config.to_dict()
        b = settings["backend"]
        if backend is not None:
            if backend not in BACKENDS:
                raise ValueError(f"backend: '{backend}' is not one of {', '.join(BACKENDS)}")
            b["map"] = b["icp"] = backend
        for key, value in (("device", device), ("preset", preset), ("combined", combined)):
            if value is not None:
                b[key] = value
        for kernel, text in (knobs or {}).items():
            if kernel not in KERNELS:
                raise ValueError(f"knobs: '{kernel}' is not a kernel ({', '.join(KERNELS)})")
            b["knobs"][kernel] = text
        self.config = Config(settings)
        self.intrinsics = as_intrinsics(intrinsics)
        self.depth_scale_m = float(depth_scale_m)
        self._core = core.Pipeline(self.config.to_json(indent=None), self.intrinsics)
        self._busy = threading.Lock()

    def process(self, depth: np.ndarray, color: np.ndarray | None = None,
                timestamp: float | None = None, *, depth_scale_m: float | None = None,
                ground_truth_T_W_C: np.ndarray | None = None) -> FrameResult:
        """One frame. depth: (H, W) uint16 (times depth_scale_m, TUM's 1/5000 by default) or
        float32 / float64 metres, 0, NaN or negative for no reading; color: (H, W, 3) uint8
        RGB registered to depth; any strides (each is copied once into the frame).
        timestamp: seconds (default index / 30). ground_truth_T_W_C: used when the config's
        pose_source is the ground truth (or for the first pose with start_at_ground_truth)."""
        depth = _array(depth, "depth")
        color = None if color is None else _array(color, "color")
        gt = None if ground_truth_T_W_C is None else _array(ground_truth_T_W_C,
                                                            "ground_truth_T_W_C")
        scale = self.depth_scale_m if depth_scale_m is None else float(depth_scale_m)
        with self._exclusive():
            r = self._core.process(depth, color, timestamp, scale, gt)
        return FrameResult(**r)

    @property
    def trajectory(self) -> Trajectory:
        with self._exclusive():
            return Trajectory(*self._core.trajectory())

    def model_points(self) -> np.ndarray:
        """The last ray cast's points (H, W, 3) float32, world frame, NaN where no surface."""
        with self._exclusive():
            return self._core.model_points()

    def model_normals(self) -> np.ndarray:
        with self._exclusive():
            return self._core.model_normals()

    def render(self, T_W_C: np.ndarray | None = None) -> np.ndarray:
        """The model shaded (H, W, 4) uint8 RGBA: the last view, or ray cast from T_W_C."""
        pose = None if T_W_C is None else _array(T_W_C, "T_W_C")
        with self._exclusive():
            return self._core.render(pose)

    def extract_mesh(self) -> Mesh:
        with self._exclusive():
            return Mesh(*self._core.extract_mesh())

    def save_mesh(self, path) -> None:
        """The map's mesh as binary PLY."""
        with self._exclusive():
            self._core.save_mesh(str(path))

    def save_map(self, path) -> None:
        """The TSDF map and the last pose, as `knobfusion run --save-map` writes it
        (docs/map_format.md); written to a temporary file renamed into place."""
        with self._exclusive():
            self._core.save_map(str(path))

    def load_map(self, path, T_W_C: np.ndarray | None = None) -> dict:
        """Go on from a saved map: the next frame is tracked against the model cast from T_W_C
        (default: the pose saved with it). The config's map settings must be the map's.
        ValueError naming the file: not a map file, newer version, truncated, corrupt, other
        settings (the pipeline is then unchanged). Returns {"T_W_C", "timestamp", "frames"}."""
        pose = None if T_W_C is None else _array(T_W_C, "T_W_C")
        with self._exclusive():
            return self._core.load_map(str(path), pose)

    def report(self) -> dict:
        """report.json's content (settings, backends, stage times, map, frames) so far."""
        with self._exclusive():
            return json.loads(self._core.report_json())

    @property
    def frames(self) -> int:
        return self._core.frames

    def _exclusive(self):
        if not self._busy.acquire(blocking=False):
            raise RuntimeError("this Pipeline is in use by another thread (use one pipeline "
                               "per thread)")
        return _Release(self._busy)


class _Release:
    def __init__(self, lock):
        self._lock = lock

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self._lock.release()
        return False
