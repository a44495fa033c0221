"""Checks a space file against the binary's own knob space (`knobfusion knobs enumerate`):

- the designs valid under the file's "ours" rules are exactly the binary's valid sets whose
  values lie in the file's value lists (so the Python port of the rules is the binary's);
- every design valid under all of the file's rules (paper-only ones too) is valid for the
  binary;
- canonical strings and hashes are the binary's (`knobfusion knobs validate` of a few).
"""
from __future__ import annotations

import dataclasses
import re
import subprocess

from .space import DesignSpace, design_hash


def _binary(binary: str, *args: str) -> str:
    done = subprocess.run([binary, "knobs", *args], capture_output=True, text=True, timeout=300)
    if done.returncode != 0:
        raise ValueError(f"{binary} knobs {' '.join(args)}: {done.stderr.strip()}")
    return done.stdout


def _projected(space: DesignSpace, rows) -> set[str]:
    return {space.canonical(tuple(int(v) for v in r)).split(";")[0] for r in rows}


def _in_lists(space: DesignSpace, canonical: str) -> bool:
    body = canonical.split(":", 1)[1]
    for part in body.split(","):
        name, _, text = part.partition("=")
        try:
            space.knob(name).parse(text)
        except (KeyError, ValueError):
            return False
    return True


def check_space(space: DesignSpace, binary: str, n_hashes: int = 3) -> str | None:
    """None when the file agrees with the binary, else what differs."""
    if not space.binary_kernel:
        return None  # the CPU baseline has no knobs of the binary
    binary_valid = {line.strip() for line in _binary(binary, "enumerate", space.binary_kernel)
                    .splitlines() if line.strip()}
    binary_here = {c for c in binary_valid if _in_lists(space, c)}
    ours_only = dataclasses.replace(space, rules=[r for r in space.rules if r.source == "ours"])
    every = space.all_values()
    ours_valid = _projected(space, every[ours_only.valid_mask(every)])
    if ours_valid != binary_here:
        return (f"our rules give {len(ours_valid)} designs, the binary {len(binary_here)}: "
                f"e.g. only ours {sorted(ours_valid - binary_here)[:1]}, only the binary's "
                f"{sorted(binary_here - ours_valid)[:1]}")
    all_valid = _projected(space, space.valid_values)
    if not all_valid <= binary_valid:
        return f"{len(all_valid - binary_valid)} designs of the file are invalid for the binary"
    for design in [tuple(int(v) for v in r) for r in space.valid_values[:: max(
            1, len(space.valid_values) // n_hashes)][:n_hashes]]:
        text = space.canonical(design).split(";")[0]
        out = _binary(binary, "validate", space.binary_kernel, space.binary_knobs(design))
        m = re.search(r"valid: (\S+) \(hash ([0-9a-f]+)\)", out)
        if not m or m.group(1) != text or m.group(2) != design_hash(text):
            return f"canonical string or hash differ for {text}: the binary says {out.strip()}"
    return None
