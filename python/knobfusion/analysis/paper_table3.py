"""Comparison of our LASSO terms with the paper's Table III (DE1 SoC, TUM fr1/room).

Terms are compared as multisets of knobs ("IndexCache·UseWI" == "UseWI·IndexCache"). A
"strict" match is the same term; a "level-equivalent" match also counts K and K^2 as one
term when knob K takes two values in the data, because then K^2 = a + b*K exactly and LASSO
can only keep one of the two (see lasso.py).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import pandas as pd

from . import results_schema as rs

if TYPE_CHECKING:  # annotations only: importing lasso pulls in scikit-learn
    from . import lasso

TABLE3_DEVICE, TABLE3_BENCHMARK = "de1-fpga/16.1", "fr1_room_100"

# Table III of the paper: (term, coefficient) and the min MSE it states (the Depth Fusion
# MSE is cut off in our copy of the paper).
PAPER_TABLE3 = {
    "depth_fusion": (None, [("XyzLoop^2", 0.130), ("CacheVoxels^2", 0.067),
                            ("CacheVoxels", 0.031), ("XyzUnroll^2", 0.031),
                            ("CacheVoxels·XyzLoopFlat", -0.023)]),
    "raycasting": (0.0010, [("UseWI", 0.261), ("VoxelClcache^2", 0.152), ("Minmax", 0.075),
                            ("IndexCache·UseWI", 0.071), ("HashClcache^2", 0.055)]),
    "icp": (0.0054, [("HessianUnroll", 0.336), ("NablaUnroll", 0.040),
                     ("Branch·NablaSumtype", 0.023), ("NablaSumtype", 0.022),
                     ("HessianUnroll·NablaSumtype", 0.016)]),
    "combined": (1e-6, [("XyzLoop^2", 0.155), ("XyzLoop", 0.051), ("XyzLoop·VoxelCache", -0.001),
                        ("XyzFlat", 0.001), ("VoxelOutUnroll^2", -0.001)]),
}


def term_key(name: str) -> tuple[str, ...]:
    """'XyzLoop^2' -> ('XyzLoop', 'XyzLoop'); 'B·A' -> ('A', 'B')."""
    if name.endswith("^2"):
        return (name[:-2],) * 2
    return tuple(sorted(name.split("·")))


def equivalent_key(key: tuple[str, ...], two_level: set[str]) -> tuple[str, ...]:
    return key[:1] if len(key) == 2 and key[0] == key[1] and key[0] in two_level else key


@dataclass
class Comparison:
    kernel: str
    ours: list[lasso.Term]
    paper: list[tuple[str, float]]
    paper_mse: float | None
    our_mse: float
    strict: int  # paper top-k terms that are in our top-k
    equivalent: int  # the same with K ~ K^2 for two-level knobs
    top1_strict: bool
    top1_equivalent: bool
    our_rank: dict  # paper term -> (rank in our non-zero terms, 1-based; coef) or None


def two_level_knobs(df: pd.DataFrame, knobs: list[str]) -> set[str]:
    return {rs.knob_display_name(k) for k in knobs if df[k].nunique() == 2}


def compare(model: lasso.LassoModel, kernel: str, df: pd.DataFrame, k: int = 5) -> Comparison:
    paper_mse, paper = PAPER_TABLE3[kernel]
    two = two_level_knobs(df[df["kernel"] == kernel], model.knobs)
    ours_top = model.top(k)
    ours_keys = [term_key(t.name) for t in ours_top]
    paper_keys = [term_key(n) for n, _ in paper[:k]]

    def eq(key):
        return equivalent_key(key, two)

    strict = sum(p in ours_keys for p in paper_keys)
    ours_eq = {eq(o) for o in ours_keys}
    ranks = {}
    for name, _ in paper:
        hit = [(i + 1, t.coef) for i, t in enumerate(model.terms) if term_key(t.name) ==
               term_key(name)]
        ranks[name] = hit[0] if hit else None
    return Comparison(
        kernel=kernel, ours=ours_top, paper=paper[:k], paper_mse=paper_mse,
        our_mse=model.min_mse, strict=strict, equivalent=sum(eq(p) in ours_eq for p in paper_keys),
        top1_strict=bool(ours_keys) and ours_keys[0] == paper_keys[0],
        top1_equivalent=bool(ours_keys) and eq(ours_keys[0]) == eq(paper_keys[0]),
        our_rank=ranks)


def is_table3_group(device: str, benchmark: str) -> bool:
    return device == TABLE3_DEVICE and benchmark == TABLE3_BENCHMARK
