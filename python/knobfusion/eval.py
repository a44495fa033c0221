"""Trajectory accuracy as the TUM benchmark computes it (the same code as `knobfusion eval`):
ATE after a rigid alignment, RPE over a time delta. Results are report.json's dicts."""
from __future__ import annotations

import json

import numpy as np

from ._native import core
from .pipeline import Trajectory


def _arrays(t, name):
    if not isinstance(t, Trajectory):
        raise TypeError(f"{name}: expected a knobfusion.Trajectory, got {type(t).__name__}")
    return (np.ascontiguousarray(t.timestamps, dtype=np.float64),
            np.ascontiguousarray(t.poses, dtype=np.float64))


def ate(estimate: Trajectory, ground_truth: Trajectory, *, max_difference_s: float = 0.02) -> dict:
    """{"translation": {"rmse_m", "mean_m", "median_m", ...}, "pairs", ...}."""
    return json.loads(core.ate_json(*_arrays(estimate, "estimate"),
                                    *_arrays(ground_truth, "ground_truth"), max_difference_s))


def rpe(estimate: Trajectory, ground_truth: Trajectory, *, delta_s: float = 1.0) -> dict:
    return json.loads(core.rpe_json(*_arrays(estimate, "estimate"),
                                    *_arrays(ground_truth, "ground_truth"), delta_s))
