"""Datasets as numpy: TUM RGB-D, ICL-NUIM, depth folders and synthetic specs, with intrinsics
and ground truth (the readers of `knobfusion run`)."""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ._native import core
from .config import Intrinsics
from .pipeline import Trajectory


@dataclass(frozen=True)
class Frame:
    index: int
    timestamp: float  # seconds
    depth: np.ndarray  # (H, W) float32 metres, 0 = no reading
    color: np.ndarray | None  # (H, W, 3) uint8 RGB, when loaded
    ground_truth_T_W_C: np.ndarray | None  # (4, 4) float64, where the ground truth covers it
    source: str  # the depth file, for messages


class Dataset:
    """A sequence: len(), [i], iteration, .intrinsics, .ground_truth (Trajectory or None)."""

    def __init__(self, spec: str, *, half_resolution: bool = True, color: bool = False,
                 intrinsics: str = "", camera: str = ""):
        self.spec = spec
        self._core = core.Dataset(spec, half_resolution, color, intrinsics, camera)

    @property
    def name(self) -> str:
        return self._core.name

    @property
    def intrinsics(self) -> Intrinsics:
        return self._core.intrinsics

    @property
    def intrinsics_source(self) -> str:
        """Where the intrinsics came from: a preset, a camera.json, the camera argument."""
        return self._core.intrinsics_source

    @property
    def ground_truth(self) -> Trajectory | None:
        gt = self._core.ground_truth()
        return None if gt is None else Trajectory(*gt)

    def __len__(self) -> int:
        return len(self._core)

    def __getitem__(self, index: int) -> Frame:
        if index < 0:
            index += len(self)
        if not 0 <= index < len(self):
            raise IndexError(f"frame {index} of a dataset of {len(self)} frames")
        return Frame(**self._core.frame(index))

    def __iter__(self):
        for i in range(len(self)):
            yield self[i]


def open_dataset(path_or_spec, *, half_resolution: bool = True, color: bool = False,
                 intrinsics: str = "", camera: str = "") -> Dataset:
    """A dataset folder (TUM RGB-D, ICL-NUIM, 7-Scenes, depth folder) or a synthetic spec such
    as "synthetic:trajectory=orbit,frames=120". half_resolution: 640x480 to 320x240 as the
    paper (and `knobfusion run`) does; color: load registered colour; intrinsics: a TUM preset
    ("ros-default", "freiburg1", ..., "auto"); camera: "fx,fy,cx,cy[,depth_scale]" as the
    CLI's --camera (else the folder's camera.json, else its format's own). Errors name the
    file: ValueError."""
    spec = str(path_or_spec) if isinstance(path_or_spec, Path) else path_or_spec
    if not isinstance(spec, str):
        raise TypeError(f"path_or_spec: expected a path or a spec string, got "
                        f"{type(path_or_spec).__name__}")
    return Dataset(spec, half_resolution=half_resolution, color=color, intrinsics=intrinsics,
                   camera=camera)
