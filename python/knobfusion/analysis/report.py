"""Markdown + PNG report of design-space results: per (device, benchmark) group a summary,
the Fig. 3-style overview, and per kernel its figure, LASSO models (throughput, ATE, resource)
and Pareto designs."""
from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from . import lasso, markdown, objectives, pareto, plots, table3_report
from . import results_schema as rs
from .paper_table3 import is_table3_group
from .results_io import LoadedResults

EPSILON = 0.05  # multiplicative epsilon of the epsilon-Pareto counts: 5 % per objective


@dataclass
class ReportOptions:
    top_k: int = 5
    paper_table3: bool = False
    recipe: lasso.LassoRecipe = field(default_factory=lasso.LassoRecipe)


def _slug(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9.]+", "_", text).strip("_")


def _model_or_reason(fit, *args):
    try:
        return fit(*args), None
    except ValueError as e:
        return None, str(e)


def _lasso_block(rows: pd.DataFrame, kernel: str, time_column: str, opts: ReportOptions) -> str:
    resource = objectives.resource_column(rows)
    fits = [("throughput", lasso.throughput_model, (rows, kernel, time_column, opts.recipe))]
    for column in ("ate", resource):
        if column and objectives.usable(rows, column).any():
            fits.append((column, lasso.metric_model, (rows, kernel, column, opts.recipe)))
    models, notes = [], []
    for label, fit, args in fits:
        model, why = _model_or_reason(fit, *args)
        if model is None:
            notes.append(f"- {label}: no model ({why})\n")
        else:
            models.append((label, model))
            notes.append(f"- {model.target}: {model.n_designs} designs, min CV MSE "
                         f"{model.min_mse:.2g}, alpha {model.alpha:.2g}, R^2 {model.r2:.2f}, "
                         f"{len(model.terms)} non-zero of {model.n_features} terms"
                         f"{'' if model.converged else ' (NOT converged: raise max_iter)'}\n")
    if not models:
        return "".join(notes) + "\n"
    headers = ["#"] + [f"{label} term (coef)" for label, _ in models]
    rows_md = [[i + 1] + [f"{m.terms[i].name} ({markdown.coef(m.terms[i].coef)})"
                          if i < len(m.terms) else "" for _, m in models]
               for i in range(opts.top_k)]
    return ("LASSO (targets min-max normalised; + = more throughput / error / resource):\n\n"
            + "".join(notes) + "\n" + markdown.table(headers, rows_md) + "\n")


def _pareto_block(rows: pd.DataFrame, time_column: str, device: str) -> str:
    resource = objectives.resource_column(rows)
    if resource is None:
        return ""
    ok = rows[objectives.usable(rows, time_column, resource)]
    hz = objectives.throughput_hz(ok, time_column).to_numpy()
    res, label = objectives.resource_values(ok, resource, device)
    points = np.c_[hz, res.to_numpy()]
    front = pareto.nondominated_mask(points, ["max", "min"])
    eps_front = pareto.epsilon_nondominated_mask(points, ["max", "min"], EPSILON, True)
    knobs = [k for k in rs.knob_columns(ok.columns) if ok[k].nunique() > 1]
    shown = ok[front].assign(hz_=hz[front], res_=res[front]).sort_values("hz_")
    table_rows = [[r.ID_x, f"{r.hz_:.3g}", f"{r.res_:.3g}",
                   "" if pd.isna(r.ate) else f"{100 * r.ate:.3f}"]
                  + [f"{getattr(r, k):g}" for k in knobs] for r in shown.itertuples()]
    return (f"Pareto designs (max throughput, min {label}): {int(front.sum())} exact, "
            f"{int(eps_front.sum())} epsilon-non-dominated (epsilon = {EPSILON:.0%} "
            f"multiplicative).\n\n"
            + markdown.table(["design", "throughput (Hz)", label, "ATE (cm)"]
                             + [rs.knob_display_name(k) for k in knobs], table_rows) + "\n")


def _kernels(group: pd.DataFrame) -> list[str]:
    """The group's kernels, the paper's first in its order."""
    present = set(group["kernel"])
    return [k for k in rs.KERNELS if k in present] + sorted(present - set(rs.KERNELS))


def _summary_rows(group: pd.DataFrame) -> list[list]:
    rows = []
    for kernel in _kernels(group):
        g = group[group["kernel"] == kernel]
        column = objectives.kernel_time_column(g, kernel)
        ok = g[objectives.usable(g, column)]
        best = ok.loc[ok[column].astype(float).idxmin()] if not ok.empty else None
        rows.append([rs.KERNELS.get(kernel, kernel), len(g), len(ok), column,
                     "" if best is None else f"{1000 / best[column]:.3g}",
                     "" if best is None else best["ID_x"],
                     ", ".join(f"{s} {n}" for s, n in g["status"].value_counts().items())])
    return rows


def group_section(group: pd.DataFrame, device: str, benchmark: str, figures: Path,
                  opts: ReportOptions) -> str:
    slug = _slug(f"{device}_{benchmark}")
    parts = [f"## {device} / {benchmark}\n\n",
             markdown.table(["kernel", "designs", "usable", "time column", "best (Hz)",
                             "best design", "status"], _summary_rows(group)), "\n"]
    overview = plots.plot_overview(group, device, figures / f"{slug}_overview.png")
    if overview:
        parts.append(f"![overview]({figures.name}/{overview.name})\n\n")
    for kernel in [k for k in _kernels(group) if k != "baseline"]:
        rows = group[group["kernel"] == kernel]
        column = objectives.kernel_time_column(rows, kernel)
        parts.append(f"### {rs.KERNELS.get(kernel, kernel)}\n\n")
        fig = plots.plot_kernel(rows, kernel, column, device, figures / f"{slug}_{kernel}.png")
        if fig:
            parts.append(f"![{kernel}]({figures.name}/{fig.name})\n\n")
        parts.append(_lasso_block(rows, kernel, column, opts))
        parts.append(_pareto_block(rows, column, device))
    return "".join(parts)


def build_report(loaded: LoadedResults, inputs: list[str], out_dir: Path,
                 opts: ReportOptions = ReportOptions()) -> Path:
    """Writes out_dir/report.md and out_dir/figures/*.png; returns the report's path."""
    table = loaded.table
    if table.empty:
        raise ValueError("no design rows in the inputs")
    figures = out_dir / "figures"
    figures.mkdir(parents=True, exist_ok=True)
    parts = ["# Design-space analysis\n\n", "Inputs: " + ", ".join(f"`{i}`" for i in inputs),
             f" ({len(table)} rows from {len(loaded.sources)} files).\n\n"]
    for path, why in loaded.skipped:
        parts.append(f"- skipped `{Path(path).name}`: {why}\n")
    if loaded.unknown_columns:
        parts.append(f"- {loaded.unknown_columns_note()}\n")
    table3_done = False
    for (device, benchmark), group in table.groupby(["device", "benchmark"], sort=True,
                                                    dropna=False):
        parts.append(group_section(group, str(device), str(benchmark), figures, opts))
        if opts.paper_table3 and is_table3_group(device, benchmark):
            parts.append(table3_report.section(group, opts.top_k)[0])
            table3_done = True
    if opts.paper_table3 and not table3_done:
        raise ValueError("--paper-table3 needs the paper's DE1 fr1_room_100 results "
                         "(seed_dse/de1/16.1/fr1_room_100) among the inputs")
    report = out_dir / "report.md"
    report.write_text("".join(parts))
    return report
