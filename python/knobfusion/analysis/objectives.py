"""Which columns the analysis optimises: kernel time, throughput, resource figure, accuracy.

Kernel time: our rows carry kernel_ms_median and kernel_ms (device time of the kernel under
test per frame: median and mean); the median is preferred, since on a shared machine a few
frames slowed by other load move the mean but not the median. The paper's rows
only have per-stage timers, so the kernel's stage stands in for it:
- depth_fusion: Fusion_integrate. Fusion = Fusion_allocate (block allocation, which stayed on
  the CPU, ~84 ms in every design) + Fusion_integrate (the FPGA kernel).
- raycasting: Raycast, the stage the kernel is part of (CreateDepths min/max image +
  CreateICPMaps). Raycast_EstimatedRaycast is the same minus a constant; both readings are
  compared in docs/paper_validation.
- icp: Tracking1.
- combined: Fusion_integrate. In combined_fpga.csv the ray cast has gone (Raycast drops from
  ~670 ms to a knob-independent ~132 ms of ICP-map post-processing, std 1 ms), and
  Fusion_integrate holds the fused kernel: 75-2604 ms, set by XyzLoop.
Rows without that stage (the paper's standalone inputs5 runs) use standalone_ms.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from . import results_schema as rs

PAPER_STAGE_OF_KERNEL = {
    "depth_fusion": "Fusion_integrate",
    "raycasting": "Raycast",
    "icp": "Tracking1",
    "combined": "Fusion_integrate",
    "baseline": "Total_time",
    "combined_icp": "Total_time",
    "depth_fusion_raycasting_icp": "Total_time",
}
# The device time of the kernel alone, where a file has it (the paper's DE5 files): a better
# measure of the kernel than its whole stage, which includes host work.
PAPER_KERNEL_TIME_OF_KERNEL = {
    "depth_fusion": "Fusion_integrate_Kernel",
    "raycasting": "Raycast_CreateICPMaps_Kernel",
    "icp": "Tracking1_Kernel",
    "combined": "Fusion_integrate_Kernel",
}
TOTAL_TIME = "Total_time"

# Logic capacity in ALMs, for logic utilisation in % (Cyclone V 5CSEMA5 on the DE1-SoC,
# Stratix V 5SGXEA7 on the DE5-Net).
LOGIC_CAPACITY_ALMS = {"de1": 32070, "de5": 234720}

# Resource figure to plot and model, in order of preference: the FPGA's fitted logic, else the
# OpenCL program's binary size (it grows with unrolling and specialisation as logic does),
# else the kernel's memory footprint; the first that varies over the designs wins (PoCL
# reports one constant private size, 1024 bytes, for every kernel, and local memory is 0 for
# most designs, which usable() would drop).
RESOURCE_PREFERENCE = ("logic", "cl_binary_bytes", "cl_private_mem_bytes", "cl_local_mem_bytes")


def _has_values(df: pd.DataFrame, column: str) -> bool:
    return column in df.columns and bool(pd.to_numeric(df[column]).gt(0).any())


def kernel_time_column(df: pd.DataFrame, kernel: str) -> str:
    """The time column that measures `kernel` in these rows."""
    for ours in ("kernel_ms_median", "kernel_ms", PAPER_KERNEL_TIME_OF_KERNEL.get(kernel)):
        if ours and _has_values(df, ours):
            return ours
    stage = PAPER_STAGE_OF_KERNEL.get(kernel)
    if stage and _has_values(df, stage):
        return stage
    if _has_values(df, "standalone_ms"):  # the paper's standalone runs (inputs5)
        return "standalone_ms"
    if stage:
        return stage
    raise ValueError(f"no kernel_ms and no known stage for kernel '{kernel}'")


def resource_column(df: pd.DataFrame) -> str | None:
    present = [c for c in RESOURCE_PREFERENCE if _has_values(df, c)]
    varying = [c for c in present if pd.to_numeric(df[c]).dropna().nunique() > 1]
    return next(iter(varying or present), None)


def usable(df: pd.DataFrame, *columns: str) -> pd.Series:
    """Rows that built, fitted and ran, with finite positive values in `columns`."""
    ok = (df["status"] == rs.STATUS_OK) & (df["fit"].fillna("Y") == "Y")
    for c in columns:
        v = pd.to_numeric(df[c], errors="coerce").astype(float)
        ok &= np.isfinite(v) & (v > 0)
    return ok


def throughput_hz(df: pd.DataFrame, time_column: str) -> pd.Series:
    return 1000.0 / df[time_column].astype(float)


def logic_capacity(device: str) -> int | None:
    board = str(device).split("-")[0].lower()
    return LOGIC_CAPACITY_ALMS.get(board)


def resource_values(df: pd.DataFrame, column: str, device: str) -> tuple[pd.Series, str]:
    """The resource figure and its axis label (logic in % of the device where known)."""
    values = df[column].astype(float)
    capacity = logic_capacity(device) if column == "logic" else None
    if capacity:
        return 100.0 * values / capacity, "Logic utilisation (%)"
    unit = rs.COLUMN_BY_NAME[column].unit
    return values, f"{column} ({unit})" if unit else column
