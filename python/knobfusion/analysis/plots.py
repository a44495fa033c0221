"""Design-space figures in the style of the paper's Fig. 3 and 5: resource use against
throughput and ATE against throughput, Pareto-optimal designs marked (matplotlib, Agg)."""
from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (the backend must be chosen first)
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from . import objectives, pareto  # noqa: E402
from . import results_schema as rs  # noqa: E402

DPI = 100
KERNEL_COLOURS = {"depth_fusion": "tab:blue", "raycasting": "tab:orange",
                  "combined": "tab:purple", "icp": "tab:green", "baseline": "tab:gray"}


def _scatter_with_front(ax, x, y, y_sense: str, colour: str, label: str) -> None:
    """Designs as dots; the (max x, y_sense y) Pareto designs as triangles joined by a line."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    ax.scatter(x, y, s=18, c=colour, edgecolors="#222222", linewidths=0.4, label=label)
    front = pareto.nondominated_mask(np.c_[x, y], ["max", y_sense])
    order = np.argsort(x[front])
    ax.plot(x[front][order], y[front][order], ls="--", lw=1, c="#222222")
    ax.scatter(x[front], y[front], s=46, marker="^", facecolors="none", edgecolors="#222222",
               linewidths=1.0, label="Pareto designs")


def _finish(fig, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    plt.close(fig)
    return path


def plot_kernel(rows: pd.DataFrame, kernel: str, time_column: str, device: str,
                path: Path) -> Path | None:
    """Resource vs throughput and ATE vs throughput of one kernel's usable designs."""
    resource = objectives.resource_column(rows)
    panels = [c for c in (resource, "ate") if c and objectives.usable(rows, c).any()]
    ok = rows[objectives.usable(rows, time_column)]
    if ok.empty or not panels:
        return None
    fig, axes = plt.subplots(1, len(panels), figsize=(4.2 * len(panels), 3.4), squeeze=False)
    title = rs.KERNELS.get(kernel, kernel)
    for ax, column in zip(axes[0], panels):
        sel = ok[objectives.usable(ok, column)]
        hz = objectives.throughput_hz(sel, time_column)
        if column == "ate":
            y, label = sel["ate"].astype(float) * 100.0, "ATE (cm)"
        else:
            y, label = objectives.resource_values(sel, column, device)
        _scatter_with_front(ax, hz, y, "min", KERNEL_COLOURS.get(kernel, "tab:red"), title)
        ax.set_xlabel(f"Throughput (Hz) = 1000 / {time_column}")
        ax.set_ylabel(label)
        ax.ticklabel_format(axis="y", useOffset=False)
        if np.ptp(y.to_numpy()) <= 1e-6 * max(abs(float(y.max())), 1.0):
            # All designs give the same value (ATE of kernels that do not change the result):
            # show that value, not rounding noise around it.
            centre = float(y.max())
            ax.set_ylim(centre - 0.1 * max(abs(centre), 1e-3), centre + 0.1 * max(abs(centre), 1e-3))
        ax.grid(alpha=0.3)
    axes[0][0].legend(fontsize=8, loc="best")
    fig.suptitle(f"{title}: {len(ok)} designs ({device})", fontsize=10)
    return _finish(fig, path)


def _application_panel(ax, group: pd.DataFrame, kernels: list[str], device: str) -> None:
    """Fig. 3(a): whole-frame throughput of each design against its kernel's logic."""
    all_x, all_y = [], []
    for kernel in kernels:
        rows = group[group["kernel"] == kernel]
        total = rows[objectives.usable(rows, objectives.TOTAL_TIME, "logic")]
        x = objectives.throughput_hz(total, objectives.TOTAL_TIME)
        y, ylabel = objectives.resource_values(total, "logic", device)
        ax.scatter(x, y, s=16, c=KERNEL_COLOURS.get(kernel, "tab:red"), edgecolors="#222222",
                   linewidths=0.4, label=rs.KERNELS[kernel])
        ax.set_ylabel(ylabel)
        all_x.append(x.to_numpy()), all_y.append(y.to_numpy())
    x, y = np.concatenate(all_x), np.concatenate(all_y)
    front = pareto.nondominated_mask(np.c_[x, y], ["max", "min"])
    order = np.argsort(x[front])
    ax.plot(x[front][order], y[front][order], ls=":", lw=1.5, c="black", label="Pareto designs")
    ax.set_xlabel("Application throughput (Hz) = 1000 / Total_time")
    ax.set_title("(a) entire application", fontsize=10)


def _kernel_panel(ax, group: pd.DataFrame, kernels: list[str], device: str) -> None:
    """Fig. 3(b): each kernel's own throughput against its logic."""
    for kernel in kernels:
        rows = group[group["kernel"] == kernel]
        column = objectives.kernel_time_column(rows, kernel)
        own = rows[objectives.usable(rows, column, "logic")]
        y, ylabel = objectives.resource_values(own, "logic", device)
        ax.scatter(objectives.throughput_hz(own, column), y, s=16,
                   c=KERNEL_COLOURS.get(kernel, "tab:red"), edgecolors="#222222",
                   linewidths=0.4, label=f"{rs.KERNELS[kernel]} ({column})")
        ax.set_ylabel(ylabel)
    ax.set_xscale("log")
    ax.set_xlabel("Kernel throughput (Hz, log)")
    ax.set_title("(b) individual kernels", fontsize=10)


def plot_overview(group: pd.DataFrame, device: str, path: Path) -> Path | None:
    """The paper's Fig. 3: (a) whole-application and (b) per-kernel throughput vs logic."""
    if objectives.resource_column(group) != "logic":
        return None

    def kernels_with(time_of) -> list[str]:
        found = []
        for kernel in [k for k in rs.KERNELS if k != "baseline"]:
            rows = group[group["kernel"] == kernel]
            if not rows.empty and objectives.usable(rows, time_of(rows, kernel), "logic").any():
                found.append(kernel)
        return found

    with_total = kernels_with(lambda rows, kernel: objectives.TOTAL_TIME)
    with_kernel = kernels_with(objectives.kernel_time_column)
    if not with_kernel:
        return None
    fig, axes = plt.subplots(1, 2 if with_total else 1, figsize=(9.0 if with_total else 4.8, 3.6),
                             squeeze=False)
    if with_total:
        _application_panel(axes[0][0], group, with_total, device)
    _kernel_panel(axes[0][-1], group, with_kernel, device)
    for ax in axes[0]:
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="best")
    fig.suptitle(f"Design spaces on {device}", fontsize=10)
    return _finish(fig, path)
