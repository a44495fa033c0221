"""The Markdown section that sets our LASSO results beside the paper's Table III: the default
recipe kernel by kernel, the other reasonable readings of the recipe, and how much the
answer depends on the cross-validation folds."""
from __future__ import annotations

import itertools

import numpy as np
import pandas as pd

from . import lasso, markdown, objectives
from . import results_schema as rs
from .paper_table3 import PAPER_TABLE3, compare

# Time columns that could stand for each kernel in the paper's CSVs (objectives.py: default).
CANDIDATE_TIMES = {
    "depth_fusion": ("Fusion_integrate", "Fusion"),
    "raycasting": ("Raycast", "Raycast_EstimatedRaycast"),
    "icp": ("Tracking1",),
    "combined": ("Fusion_integrate", "Fusion", "Total_time"),
}
STANDARDISE_OPTIONS = (lasso.STANDARDISE_KNOBS, lasso.STANDARDISE_TERMS, lasso.STANDARDISE_BOTH)
STABILITY_SEEDS = range(20)


def _kernel_block(df: pd.DataFrame, kernel: str, k: int) -> tuple[str, object]:
    model = lasso.throughput_model(df, kernel)
    c = compare(model, kernel, df, k)
    rows = []
    for i in range(k):
        p_name, p_coef = c.paper[i] if i < len(c.paper) else ("", None)
        ours = c.ours[i] if i < len(c.ours) else None
        hit = c.our_rank.get(p_name) if p_name else None
        rows.append([i + 1, p_name, markdown.coef(p_coef) if p_coef is not None else "",
                     f"{hit[0]} ({markdown.coef(hit[1])})" if hit else "not selected",
                     ours.name if ours else "", markdown.coef(ours.coef) if ours else ""])
    paper_mse = "not legible in our copy" if c.paper_mse is None else f"{c.paper_mse:.2g}"
    text = (f"### {rs.KERNELS[kernel]}: {model.target}, {model.n_designs} designs\n\n"
            + markdown.table(["#", "paper term", "paper coef", "paper term's rank in ours (coef)",
                              "our term", "our coef"], rows)
            + f"\nMin CV MSE: ours {model.min_mse:.2g} (alpha {model.alpha:.2g}, "
              f"{len(model.terms)} non-zero of {model.n_features} terms), paper {paper_mse}. "
              f"Paper's top {k} in our top {k}: {c.strict} strict, {c.equivalent} "
              f"level-equivalent; top term {'agrees' if c.top1_strict else 'differs'}"
              f"{' (level-equivalent)' if c.top1_equivalent and not c.top1_strict else ''}.\n\n")
    return text, c


def readings_rows(df: pd.DataFrame, k: int = 5) -> list[list]:
    rows = []
    for kernel, times in CANDIDATE_TIMES.items():
        for column, how in itertools.product(times, STANDARDISE_OPTIONS):
            m = lasso.throughput_model(df, kernel, column, lasso.LassoRecipe(standardise=how))
            c = compare(m, kernel, df, k)
            rows.append([rs.KERNELS[kernel], column, how, f"{m.min_mse:.2g}", c.strict,
                         c.equivalent, "yes" if c.top1_strict else "no",
                         ", ".join(t.name for t in m.top(3))])
    return rows


def stability_rows(df: pd.DataFrame, k: int = 5) -> list[list]:
    rows = []
    for kernel in CANDIDATE_TIMES:
        column = objectives.kernel_time_column(df[df["kernel"] == kernel], kernel)
        results = [compare(lasso.throughput_model(df, kernel, column,
                                                  lasso.LassoRecipe(shuffle_seed=s)), kernel, df, k)
                   for s in STABILITY_SEEDS]
        strict = np.array([c.strict for c in results])
        equivalent = np.array([c.equivalent for c in results])
        rows.append([rs.KERNELS[kernel], column, len(results),
                     f"{np.mean([c.top1_strict for c in results]):.0%}",
                     f"{strict.min()}-{strict.max()} (median {np.median(strict):g})",
                     f"{equivalent.min()}-{equivalent.max()} (median {np.median(equivalent):g})"])
    return rows


def section(df: pd.DataFrame, k: int = 5) -> tuple[str, list]:
    """Markdown comparing `df` (the DE1 fr1_room_100 rows) with Table III; and the comparisons."""
    parts = ["## Comparison with the paper's Table III\n\n",
             "Default recipe (lasso.py): knobs standardised, then degree-2 terms; LassoCV with "
             "10 consecutive (unshuffled) folds over 100 alphas; throughput min-max "
             "normalised; kernel time columns as in objectives.py. Terms match as knob "
             "multisets; 'level-equivalent' also counts K and K^2 as one for a two-level "
             "knob K (paper_table3.py).\n\n"]
    comparisons = []
    for kernel in PAPER_TABLE3:
        text, c = _kernel_block(df, kernel, k)
        parts.append(text)
        comparisons.append(c)
    parts.append("### Other readings of the recipe (unshuffled folds)\n\n"
                 "standardise: `knobs` = standardise knobs then expand (default), `terms` = "
                 "expand raw knobs then standardise each term, `both` = standardise, expand, "
                 "standardise again.\n\n")
    parts.append(markdown.table(["kernel", "time column", "standardise", "min MSE",
                                 f"strict /{k}", f"level-equiv. /{k}", "top term agrees",
                                 "our top 3"], readings_rows(df, k)))
    parts.append(f"\n### Fold sensitivity: default recipe, KFold(10, shuffle=True, "
                 f"random_state=s) for s = 0..{max(STABILITY_SEEDS)}\n\n")
    parts.append(markdown.table(["kernel", "time column", "seeds", "top term agrees",
                                 f"strict /{k}", f"level-equiv. /{k}"], stability_rows(df, k)))
    return "".join(parts), comparisons
