"""Maps one of the paper's published CSVs onto the results_schema columns.

The release (seed_dse/<board>/<version>/<benchmark>/<kernel>_<fpga|cpu>.csv) names a design
ID_x (ID in the standalone inputs5 files), its knobs knob_* (param_* for the CPU baseline),
and stores 0 for a timer that did not run ("ignore columns with 0", its results/README.md)
and 999 for a standalone time that was not measured (every design that failed to fit has it).
Kernel, device and benchmark come from the file's path; status from fit, verif and the times.
"""
from __future__ import annotations

import re
from pathlib import Path

import pandas as pd

from . import results_schema as rs

_DROPPED = ("ID_int", "ID_y", "verif", "error")  # file indices and the Y/N flags used below
_STANDALONE_TIMES = ("time", "time_fpga", "time_cpu")
_NOT_MEASURED_MS = 999.0


def is_paper_layout(columns) -> bool:
    """The paper's files never name the kernel in a column; ours always do."""
    return "kernel" not in columns


def describe_path(path: Path) -> tuple[str, str, str]:
    """(kernel, device, benchmark) of seed_dse/<board>/<version>/<benchmark>/<kernel>_<target>.csv."""
    stem = path.stem
    kernel, _, target = stem.rpartition("_")
    if kernel not in rs.KERNELS or target not in ("fpga", "cpu"):
        raise ValueError(f"cannot tell the kernel from the file name '{path.name}': expected "
                         f"<kernel>_fpga.csv or <kernel>_cpu.csv, kernel one of "
                         f"{list(rs.KERNELS)}")
    parts = path.resolve().parts
    benchmark = parts[-2] if len(parts) >= 2 else ""
    version = parts[-3] if len(parts) >= 3 else ""
    board = parts[-4] if len(parts) >= 4 else ""
    device = f"{board}-{target}/{version}" if re.fullmatch(r"\d+\.\d+", version) else target
    return kernel, device, benchmark


def paper_to_schema(raw: pd.DataFrame, path: Path, error_type) -> pd.DataFrame:
    """`raw`: the CSV read as strings (None = empty). Returns schema columns, still untyped."""
    try:
        kernel, device, benchmark = describe_path(path)
    except ValueError as e:
        raise error_type(path, 0, str(e)) from None
    t = raw.drop(columns=[c for c in raw.columns if str(c).startswith("Unnamed") or c == ""])
    if "ID_x" in t.columns:
        t = t.drop(columns=[c for c in ("ID",) if c in t.columns])
    else:
        t = t.rename(columns={"ID": "ID_x"})
    t = t.rename(columns={c: rs.KNOB_PREFIX + c[len("param_"):]
                          for c in t.columns if c.startswith("param_")})
    t["ID_x"] = t["ID_x"].map(lambda s: None if s is None else s.replace("\\", "/").split("/")[-1])
    status, why = _status(t)
    for name in _STANDALONE_TIMES:
        if name in t.columns:
            ms = pd.to_numeric(t.pop(name), errors="coerce")
            t["standalone_ms"] = ms.where(ms != _NOT_MEASURED_MS)
    for c in t.columns:
        if c in rs.TIME_COLUMN_NAMES and c != "standalone_ms":
            ms = pd.to_numeric(t[c], errors="coerce")
            t[c] = t[c].where(~(ms == 0), None)
    t = t.drop(columns=[c for c in _DROPPED if c in t.columns])
    t["kernel"], t["device"], t["benchmark"] = kernel, device, benchmark
    t["status"], t["error"] = status, why
    return t


def _status(t: pd.DataFrame) -> tuple[pd.Series, pd.Series]:
    n = len(t)
    status = pd.Series([rs.STATUS_OK] * n, index=t.index, dtype=object)
    why = pd.Series([None] * n, index=t.index, dtype=object)
    times = [c for c in t.columns if c in rs.TIME_COLUMN_NAMES or c in _STANDALONE_TIMES]
    if times:
        ms = t[times].apply(pd.to_numeric, errors="coerce")
        timed = ((ms > 0) & (ms != _NOT_MEASURED_MS)).any(axis=1)
        status[~timed] = rs.STATUS_RUN_FAILED
        why[~timed] = "no timing recorded"
    if "verif" in t.columns:
        failed = (t["verif"] == "F") | (t.get("error", pd.Series(index=t.index)) == "Y")
        status[failed] = rs.STATUS_INVALID
        why[failed] = "output failed verification"
    if "fit" in t.columns:
        unfit = t["fit"] == "N"
        status[unfit] = rs.STATUS_BUILD_FAILED
        why[unfit] = "did not fit the device"
    return status, why
