"""A stand-in for BinaryEvaluator in tests: a deterministic, fast function of the design that
fills the same columns, optionally slow (to be killed mid-run) or failing for some designs."""
from __future__ import annotations

import time
import zlib
from dataclasses import dataclass

from ..analysis import results_schema as rs
from .space import DesignSpace


@dataclass
class FakeEvaluator:
    sleep_s: float = 0.0
    fail_every: int = 0  # every n-th design (by hash) fails to run; 0: none

    def evaluate(self, space: DesignSpace, design, heartbeat=lambda: None) -> dict:
        broken = space.broken_rule(design)
        if broken is not None:
            return {"status": rs.STATUS_INVALID, "error": f"breaks {broken.id}: {broken.text}"}
        time.sleep(self.sleep_s)
        heartbeat()
        h = zlib.crc32(space.canonical(design).encode())
        if self.fail_every and h % self.fail_every == 0:
            return {"status": rs.STATUS_RUN_FAILED, "error": "fake: this design crashes"}
        ms = 1.0 + sum((i + 1) * v for i, v in enumerate(design)) % 17
        return {"status": rs.STATUS_OK, "fit": "Y", "kernel_ms": ms, "kernel_ms_median": ms,
                "ate": 0.01 + (h % 100) / 1e4, "cl_binary_bytes": 1000 + h % 5000,
                "frames": 5, "Total_time": 2 * ms, "eval_s": self.sleep_s}
