"""The OpenCL kernels' knob spaces (from their space files), validation, presets, enumeration."""
from __future__ import annotations

import json
from functools import lru_cache

from ._native import core


def _require_opencl():
    if not core.has_opencl:
        raise RuntimeError("this build of knobfusion has no OpenCL backend, so no knob spaces")


@lru_cache(maxsize=None)
def _spaces() -> dict:
    _require_opencl()
    return {s["kernel"]: s for s in json.loads(core.knob_spaces_json())}


def spaces() -> dict:
    """{kernel: space}: knobs (name, values, labels, default, paper name, ...), rules (id, text,
    clauses), combinations and valid counts; what `knobfusion knobs list --json` prints."""
    return json.loads(json.dumps(_spaces()))


def validate(kernel: str, knobs: str) -> str:
    """The canonical string of a knob set ("fusion:xyz_loop=wi,..."); ValueError naming the rule
    it breaks or the value that is not allowed."""
    _require_opencl()
    return core.validate_knobs(kernel, knobs)[0]


def presets() -> dict:
    """{preset: {kernel: canonical knob set}}."""
    _require_opencl()
    kernels = ("fusion", "raycast", "combined", "icp")
    return {name: dict(zip(kernels, sets)) for name, sets in core.knob_presets()}


def enumerate_sets(kernel: str, valid_only: bool = True) -> list[str]:
    _require_opencl()
    return core.enumerate_knobs(kernel, valid_only)
