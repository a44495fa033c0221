"""The kernels' knob spaces as the binary exports them (`knobfusion knobs list <kernel> --json`).

The space files of backend/opencl/knobs/spaces/ are the one source of a kernel's knobs, their
metadata and its validity rules; the binary embeds them, resolves Combined's inheritance from
Depth Fusion, and exports the result, which is what the DSE's study files build on.
"""
from __future__ import annotations

import json
import os
import shutil
import subprocess
from functools import lru_cache
from pathlib import Path

REPO = Path(__file__).resolve().parents[3]


def default_binary() -> str:
    """$KF_BINARY, else the source tree's build/knobfusion, else `knobfusion` on PATH (an
    installed package is not in a source tree)."""
    if os.environ.get("KF_BINARY"):
        return os.environ["KF_BINARY"]
    built = REPO / "build" / "knobfusion"
    if built.exists():
        return str(built)
    return shutil.which("knobfusion") or str(built)


class KernelSpaceError(ValueError):
    """The binary could not give a kernel's space; names the binary and the kernel."""


@lru_cache(maxsize=None)
def kernel_space(kernel: str, binary: str | None = None) -> dict:
    """The binary's JSON export of one kernel's space (knobs, rules with their clauses)."""
    binary = binary or default_binary()
    try:
        done = subprocess.run([binary, "knobs", "list", kernel, "--json"], capture_output=True,
                              text=True, timeout=120)
    except (OSError, subprocess.SubprocessError) as e:
        raise KernelSpaceError(f"cannot run {binary} knobs list {kernel} --json: {e} "
                               "(build the binary, or set KF_BINARY)") from None
    if done.returncode != 0:
        raise KernelSpaceError(f"{binary} knobs list {kernel} --json: {done.stderr.strip()}")
    try:
        (space,) = json.loads(done.stdout)
    except (ValueError, TypeError) as e:
        raise KernelSpaceError(f"{binary} knobs list {kernel} --json: not one space ({e})") \
            from None
    return space
