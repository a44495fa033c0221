"""Which designs of a space to measure: all valid ones, a uniform random sample of them, or a
Latin-hypercube sample over the knobs' levels. Every plan is deterministic for its seed, so
every worker and every resumed run computes the same list.

LHS over categorical levels: scipy's LatinHypercube draws n points in [0, 1)^d, one per knob
that varies; a coordinate u becomes level floor(u * levels), so each level of a knob with L
levels appears floor(n / L) or ceil(n / L) times (the stratification LHS promises, exact in
every margin). The rules then reject some points. A rule says "when these knobs take these
values, those must take those", so a broken rule is repaired on its `require` side: the
dependent knobs (the unroll factor of a loop that is not there, the size of work-groups that
are not used) move to a random allowed value, and the knobs that chose the structure keep
their stratified levels. A point still invalid after that, or one already chosen, is replaced
by the valid, not yet chosen design nearest to it in Hamming distance (ties at random).
"""
from __future__ import annotations

import numpy as np
from scipy.stats import qmc

from .space import DesignSpace

METHODS = ("full", "random", "lhs")


def full(space: DesignSpace) -> np.ndarray:
    return space.valid_values


def random_sample(space: DesignSpace, n: int, seed: int) -> np.ndarray:
    valid = space.valid_values
    if n >= len(valid):
        return valid
    rng = np.random.default_rng(seed)
    return valid[np.sort(rng.choice(len(valid), size=n, replace=False))]


def _repair(space: DesignSpace, point: list[int], rng) -> list[int]:
    index = {k.name: i for i, k in enumerate(space.knobs)}
    for _ in range(4 * len(space.rules) + 1):
        rule = space.broken_rule(tuple(point))
        if rule is None:
            break
        for name, allowed in rule.require.items():
            if point[index[name]] not in allowed:
                point[index[name]] = int(rng.choice(allowed))
    return point


def nearest_valid(space: DesignSpace, design, seed: int) -> tuple[int, ...]:
    """A valid design close to `design`: its broken rules repaired, else the nearest valid."""
    rng = np.random.default_rng(seed)
    point = tuple(_repair(space, list(design), rng))
    if space.broken_rule(point) is None:
        return point
    valid = space.valid_values
    distance = (valid != np.array(point)).sum(axis=1)
    return tuple(int(v) for v in valid[int(rng.choice(np.flatnonzero(distance == distance.min())))])


def lhs(space: DesignSpace, n: int, seed: int) -> np.ndarray:
    valid = space.valid_values
    if n >= len(valid):
        return valid
    varying = [i for i, k in enumerate(space.knobs) if len(k.values) > 1]
    n_levels = np.array([len(space.knobs[i].values) for i in varying])
    u = qmc.LatinHypercube(d=len(varying), seed=seed).random(n)
    wanted = np.minimum((u * n_levels).astype(int), n_levels - 1)  # (n, d) level indices
    rng = np.random.default_rng(seed)
    key = {tuple(row): j for j, row in enumerate(valid)}
    taken = np.zeros(len(valid), dtype=bool)
    chosen = []
    for levels in wanted:
        point = [k.values[0] for k in space.knobs]
        for i, level in zip(varying, levels):
            point[i] = space.knobs[i].values[level]
        point = _repair(space, point, rng)
        j = key.get(tuple(point))
        if j is None or taken[j]:
            distance = (valid != np.array(point)).sum(axis=1)
            distance[taken] = np.iinfo(distance.dtype).max
            j = int(rng.choice(np.flatnonzero(distance == distance.min())))
        taken[j] = True
        chosen.append(j)
    return valid[np.array(chosen)]


def plan(space: DesignSpace, method: str, n: int | None, seed: int) -> list[tuple[int, ...]]:
    """The designs `method` picks from `space` (n: how many; None or 0: all valid ones)."""
    if method == "full" or not n:
        rows = full(space)
    elif method == "random":
        rows = random_sample(space, n, seed)
    elif method == "lhs":
        rows = lhs(space, n, seed)
    else:
        raise ValueError(f"unknown sampling method '{method}' (one of {METHODS})")
    return [tuple(int(v) for v in row) for row in rows]


def interleave(plans: list[list]) -> list:
    """Merges plans so that each is spread evenly over the whole run (item j of a plan of m
    sits at (j + 0.5) / m): slow drift of the machine's load then hits every space alike."""
    keyed = [((j + 0.5) / len(p), i, item) for i, p in enumerate(plans) for j, item in enumerate(p)]
    return [item for _, _, item in sorted(keyed, key=lambda t: (t[0], t[1]))]
