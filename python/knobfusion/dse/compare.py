"""`knobfusion dse compare RESULTS...`: per kernel the best and the worst measured OpenCL design
against the native CPU backend on the same benchmark, as Markdown.

Best / worst: least / most kernel_ms_median (device time of the kernel per frame, median over
frames; ICP, launched many times a frame, has the mean kernel_ms only) among the designs that
ran (status ok). The comparison is stage against stage, both
wall-clock medians over frames from knobfusion run's own timers: the OpenCL design's stage
(fuse, raycast, combined or track: kernel launch, transfers and host work of that stage) and the
same stage of the CPU baseline runs (kernel "baseline", median over its repeats). The Combined
kernel is set against the CPU backend's Combined algorithm (a baseline space with --combined)
when the results have it, else against the CPU fuse + raycast stages it replaces.
"""
from __future__ import annotations

import argparse
import sys

import pandas as pd

from ..analysis import markdown
from ..analysis import results_schema as rs
from ..analysis.results_io import ResultsError, load_results

STAGE_OF_KERNEL = {"depth_fusion": "fuse", "raycasting": "raycast", "combined": "combined",
                   "icp": "track"}
TARGET_RATIO = 1.5  # the project's target: the best OpenCL design within 1.5x of the CPU


def _median(rows: pd.DataFrame, column: str) -> float:
    return float(pd.to_numeric(rows[column], errors="coerce").median())


def cpu_stage_ms(baseline: pd.DataFrame, kernel: str) -> tuple[float, str]:
    """The CPU backend's time of the stage `kernel` replaces, and what it is."""
    plain = baseline[~baseline["design"].fillna("").str.contains("--combined")]
    combined = baseline[baseline["design"].fillna("").str.contains("--combined")]
    if kernel == "combined":
        if len(combined):
            return _median(combined, "stage_combined_ms_median"), "CPU Combined stage"
        return (_median(plain, "stage_fuse_ms_median") + _median(plain, "stage_raycast_ms_median"),
                "CPU fuse + raycast stages")
    stage = STAGE_OF_KERNEL[kernel]
    return _median(plain, f"stage_{stage}_ms_median"), f"CPU {stage} stage"


def comparison_rows(table: pd.DataFrame) -> list[list]:
    ok = table[table["status"] == rs.STATUS_OK]
    baseline = ok[ok["kernel"] == "baseline"]
    if baseline.empty:
        raise ValueError("no CPU baseline rows (kernel 'baseline') among the results")
    rows = []
    for kernel, stage in STAGE_OF_KERNEL.items():
        designs = ok[ok["kernel"] == kernel]
        time_column = "kernel_ms_median" if designs["kernel_ms_median"].notna().any() \
            else "kernel_ms"
        designs = designs.dropna(subset=[time_column])
        if designs.empty:
            continue
        cpu_ms, cpu_what = cpu_stage_ms(baseline, kernel)
        order = designs.sort_values(time_column, kind="stable")
        for label, row in (("best", order.iloc[0]), ("worst", order.iloc[-1])):
            stage_ms = float(row[f"stage_{stage}_ms_median"])
            rows.append([rs.KERNELS[kernel], label, f"`{row['design']}`",
                         f"{row[time_column]:.2f}" + ("" if time_column == "kernel_ms_median"
                                                      else " (mean)"),
                         f"{stage_ms:.2f}", f"{cpu_ms:.2f}",
                         cpu_what, f"{stage_ms / cpu_ms:.2f}",
                         "" if label == "worst" else
                         ("yes" if stage_ms <= TARGET_RATIO * cpu_ms else "no"),
                         f"{100 * row['ate']:.2f}", int(row["tracking_failures"] or 0),
                         f"{len(designs)} of {int((table['kernel'] == kernel).sum())}"])
    return rows


def comparison_markdown(table: pd.DataFrame) -> str:
    headers = ["kernel", "design", "knob set", "kernel ms per frame (median)", "OpenCL stage ms",
               "CPU stage ms", "CPU reference", "stage ratio", f"within {TARGET_RATIO}x",
               "ATE (cm)", "tracking failures", "designs ok"]
    base = table[(table["kernel"] == "baseline") & (table["status"] == rs.STATUS_OK)]
    n_combined = int(base["design"].fillna("").str.contains("--combined").sum())
    return (markdown.table(headers, comparison_rows(table))
            + f"\nCPU reference: median over {len(base) - n_combined} CPU-backend runs of the "
              f"same benchmark ({n_combined} more with --combined for the Combined kernel).\n")


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="knobfusion dse compare", description=__doc__.split("\n")[0])
    p.add_argument("results", nargs="+", help="result CSV / SQLite files or folders")
    p.add_argument("--study", default=None, help="only rows of this study")
    args = p.parse_args(sys.argv[1:] if argv is None else argv)
    try:
        table = load_results(args.results).table
        if args.study:
            table = table[table["study"] == args.study]
        print(comparison_markdown(table), end="")
    except (ResultsError, ValueError, OSError) as e:
        print(f"knobfusion dse compare: error: {e}", file=sys.stderr)
        return 1
    return 0
