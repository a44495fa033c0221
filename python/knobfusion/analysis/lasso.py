"""The paper's LASSO analysis (its section V-B, Tables III/IV) of a design space.

Recipe: target = throughput (1/time of the kernel, see objectives.py), min-max normalised to
[0, 1]; inputs = the knobs that vary, standardised (zero mean, unit variance), expanded to
degree-2 polynomial terms (squares and pairwise products, no bias column); LassoCV picks the
L1 penalty alpha with the least mean squared error over K-fold cross-validation (K = 10);
the terms are ranked by |coefficient| of that model. Folds are consecutive blocks of rows
(sklearn's unshuffled KFold) unless a shuffle seed is given, so the result is deterministic.

A two-level knob's square is an affine function of the knob, so the two columns are
collinear; LASSO keeps whichever has the larger spread after standardisation, which for a
knob set in fewer than ~15 % of the designs is the square (hence the paper's "XyzLoop^2").
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np
import pandas as pd
from sklearn.exceptions import ConvergenceWarning
from sklearn.linear_model import LassoCV
from sklearn.model_selection import KFold
from sklearn.preprocessing import PolynomialFeatures

from . import objectives
from . import results_schema as rs

STANDARDISE_KNOBS = "knobs"  # standardise knobs, then expand (default; matches Table III best)
STANDARDISE_TERMS = "terms"  # expand raw knobs, then standardise every term
STANDARDISE_BOTH = "both"  # standardise knobs, expand, standardise the terms again


@dataclass(frozen=True)
class LassoRecipe:
    n_folds: int = 10
    shuffle_seed: int | None = None  # None: consecutive folds, as sklearn's KFold default
    standardise: str = STANDARDISE_KNOBS
    n_alphas: int = 100
    max_iter: int = 100_000
    min_max_target: bool = True


@dataclass(frozen=True)
class Term:
    name: str  # display name: "XyzLoop", "XyzLoop^2", "CacheVoxels·XyzLoopFlat"
    knobs: tuple[str, ...]  # knob columns, one entry per power ("knob_a", "knob_a") for a^2
    coef: float


@dataclass
class LassoModel:
    target: str
    n_designs: int
    knobs: list[str]  # knob columns that entered (varying ones)
    dropped_knobs: list[str]  # constant over the designs
    terms: list[Term]  # non-zero terms, largest |coef| first
    min_mse: float  # least mean CV squared error over the alpha grid
    alpha: float
    r2: float  # in-sample R^2 of the chosen model
    n_features: int
    converged: bool = True  # the final fit stopped before max_iter
    recipe: LassoRecipe = field(default_factory=LassoRecipe)

    def top(self, k: int = 5) -> list[Term]:
        return self.terms[:k]


def term_name(knobs: tuple[str, ...]) -> str:
    names = [rs.knob_display_name(k) for k in knobs]
    if len(names) == 2 and names[0] == names[1]:
        return f"{names[0]}^2"
    return "·".join(names)


def _features(x: np.ndarray, knob_cols: list[str], how: str):
    def standardise(a):
        return (a - a.mean(axis=0)) / a.std(axis=0)

    if how not in (STANDARDISE_KNOBS, STANDARDISE_TERMS, STANDARDISE_BOTH):
        raise ValueError(f"unknown standardise option '{how}'")
    inputs = x if how == STANDARDISE_TERMS else standardise(x)
    poly = PolynomialFeatures(degree=2, include_bias=False)
    f = poly.fit_transform(inputs)
    keep = f.std(axis=0) > 1e-9 * max(1.0, float(np.abs(f).max()))  # z^2 of a 50/50 knob is 1
    f = f[:, keep]
    if how != STANDARDISE_KNOBS:
        f = standardise(f)
    terms = [tuple(k for k, p in zip(knob_cols, row) for _ in range(p)) for row in poly.powers_]
    return f, [t for t, kept in zip(terms, keep) if kept]


def fit_lasso(knobs: pd.DataFrame, target, recipe: LassoRecipe = LassoRecipe(),
              target_name: str = "target") -> LassoModel:
    """Fits the recipe on knob columns `knobs` (one row per design) and target values."""
    y = np.asarray(target, dtype=float)
    if len(y) != len(knobs):
        raise ValueError("knobs and target differ in length")
    if not np.all(np.isfinite(y)):
        raise ValueError(f"{target_name}: non-finite target values")
    cols = rs.knob_columns(knobs.columns)
    x_all = knobs[cols].to_numpy(dtype=float)
    if np.isnan(x_all).any():
        bad = [c for c, n in zip(cols, np.isnan(x_all).sum(axis=0)) if n]
        raise ValueError(f"{target_name}: knob values missing in {bad}")
    # Differences at rounding level are no signal (e.g. the same ATE from every design whose
    # kernel matches the CPU's bit for bit, summed in a different order).
    if len(y) < 3 or np.ptp(y) <= 1e-9 * np.abs(y).max():
        raise ValueError(f"{target_name}: need >= 3 designs with differing values, got {len(y)}"
                         f"{' (all equal to rounding)' if len(y) >= 3 else ''}")
    varying = [i for i in range(len(cols)) if np.ptp(x_all[:, i]) > 0]
    if not varying:
        raise ValueError(f"{target_name}: no knob varies over the {len(y)} designs")
    n_folds = min(recipe.n_folds, len(y))
    if recipe.min_max_target:
        y = (y - y.min()) / np.ptp(y)
    used = [cols[i] for i in varying]
    f, terms = _features(x_all[:, varying], used, recipe.standardise)
    folds = KFold(n_folds, shuffle=recipe.shuffle_seed is not None,
                  random_state=recipe.shuffle_seed)
    with warnings.catch_warnings():  # reported as LassoModel.converged instead
        warnings.simplefilter("ignore", ConvergenceWarning)
        model = LassoCV(alphas=recipe.n_alphas, cv=folds, max_iter=recipe.max_iter).fit(f, y)
    order = np.argsort(-np.abs(model.coef_), kind="stable")
    ranked = [Term(term_name(terms[i]), terms[i], float(model.coef_[i]))
              for i in order if model.coef_[i] != 0]
    return LassoModel(
        target=target_name, n_designs=len(y), knobs=used,
        dropped_knobs=[c for c in cols if c not in used], terms=ranked,
        min_mse=float(model.mse_path_.mean(axis=1).min()), alpha=float(model.alpha_),
        r2=float(model.score(f, y)), n_features=f.shape[1],
        converged=bool(model.n_iter_ < recipe.max_iter), recipe=recipe)


def _design_knobs(rows: pd.DataFrame, kernel: str) -> pd.DataFrame:
    """The kernel's knob columns, in the paper's CSV order where known (it names the terms)."""
    cols = [c for c in rs.knob_columns(rows.columns) if rows[c].notna().any()]
    paper = rs.PAPER_KNOBS.get(kernel, ())
    rank = {c: paper.index(c) if c in paper else len(paper) + i for i, c in enumerate(cols)}
    return rows[sorted(cols, key=rank.__getitem__)]


def throughput_model(df: pd.DataFrame, kernel: str, time_column: str | None = None,
                     recipe: LassoRecipe = LassoRecipe()) -> LassoModel:
    """LASSO of throughput = 1/time over the kernel's usable designs in `df`."""
    rows = df[df["kernel"] == kernel]
    column = time_column or objectives.kernel_time_column(rows, kernel)
    rows = rows[objectives.usable(rows, column)]
    y = objectives.throughput_hz(rows, column)
    return fit_lasso(_design_knobs(rows, kernel), y, recipe, f"throughput (1/{column})")


def metric_model(df: pd.DataFrame, kernel: str, column: str,
                 recipe: LassoRecipe = LassoRecipe()) -> LassoModel:
    """LASSO of a figure itself (ate, logic...), min-max normalised: +coef = more of it."""
    rows = df[df["kernel"] == kernel]
    rows = rows[objectives.usable(rows, column)]
    return fit_lasso(_design_knobs(rows, kernel), rows[column].astype(float), recipe, column)
