"""Pareto fronts of design spaces: the exact non-dominated set and the epsilon-non-dominated
set of Laumanns, Thiele, Deb, Zitzler, "Combining convergence and diversity in evolutionary
multiobjective optimization" (Evolutionary Computation 10(3), 2002).

Objectives are columns of an (n, m) array, each with a sense "min" or "max". Rows with a
non-finite value never enter a front.

epsilon-dominance (their section 3): objective space is cut into boxes
b_i = floor(g_i / eps_i) of the minimised objectives g (additive epsilon), or of log g with
eps_i -> log(1 + eps_i) (multiplicative epsilon, positive objectives only). A box survives when
no other occupied box dominates it; each surviving box keeps one design, the one closest to
the box's lower corner b * eps (which is never dominated inside its box), ties to the lower
row index. This is the set their box-dominance archive converges to, whatever the order of
insertion; it has at most one design per box, so eps bounds the front's density.
"""
from __future__ import annotations

import numpy as np

SENSES = ("min", "max")


def _as_min(points, senses) -> np.ndarray:
    """Points as a float array of objectives to minimise."""
    g = np.array(points, dtype=float, copy=True)
    if g.ndim != 2:
        raise ValueError(f"points must be (n, m), got shape {g.shape}")
    if len(senses) != g.shape[1]:
        raise ValueError(f"{len(senses)} senses for {g.shape[1]} objectives")
    for i, s in enumerate(senses):
        if s not in SENSES:
            raise ValueError(f"sense must be 'min' or 'max', got {s!r}")
        if s == "max":
            g[:, i] = -g[:, i]
    return g


def _nondominated(g: np.ndarray, candidates: np.ndarray) -> np.ndarray:
    """Among rows `candidates` of minimisation array g, those no other candidate dominates."""
    keep = np.zeros(len(g), dtype=bool)
    sub = g[candidates]
    for pos, row in zip(candidates, sub):
        no_worse = np.all(sub <= row, axis=1)
        better = np.any(sub < row, axis=1)
        keep[pos] = not np.any(no_worse & better)
    return keep


def dominates(a, b, senses) -> bool:
    """True when design a is no worse than b in every objective and better in one."""
    g = _as_min([a, b], senses)
    return bool(np.all(g[0] <= g[1]) and np.any(g[0] < g[1]))


def nondominated_mask(points, senses) -> np.ndarray:
    """Boolean mask of the exact Pareto front (equal designs are all kept)."""
    g = _as_min(points, senses)
    finite = np.flatnonzero(np.all(np.isfinite(g), axis=1))
    return _nondominated(g, finite)


def epsilon_nondominated_mask(points, senses, eps, multiplicative: bool = False) -> np.ndarray:
    """Boolean mask of the epsilon-Pareto set (one design per non-dominated eps-box)."""
    g = _as_min(points, senses)
    eps = np.broadcast_to(np.asarray(eps, dtype=float), (g.shape[1],))
    if not np.all(eps > 0):
        raise ValueError(f"epsilon must be > 0, got {eps}")
    finite = np.all(np.isfinite(g), axis=1)
    if multiplicative:
        raw = np.array(points, dtype=float)
        if np.any(raw[finite] <= 0):
            raise ValueError("multiplicative epsilon needs positive objective values")
        with np.errstate(divide="ignore", invalid="ignore"):
            g = np.log(np.abs(g)) * np.sign(g)  # log f for "min", -log f for "max"
        eps = np.log1p(eps)
    rows = np.flatnonzero(finite)
    boxes = np.floor(g / eps)
    box_ids, owner = np.unique(boxes[rows], axis=0, return_inverse=True)
    owner = owner.ravel()
    kept_boxes = _nondominated(box_ids, np.arange(len(box_ids)))
    mask = np.zeros(len(g), dtype=bool)
    for b in np.flatnonzero(kept_boxes):
        members = rows[owner == b]
        dist = np.linalg.norm(g[members] - box_ids[b] * eps, axis=1)
        mask[members[np.argmin(dist)]] = True  # argmin takes the first of equals
    return mask
