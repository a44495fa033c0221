"""Helpers of the DSE tests: run the driver as a process, read its SQLite store."""
from __future__ import annotations

import os
import sqlite3
import subprocess
import sys
import time

from conftest import REPO

SPACES = REPO / "dse" / "spaces"
TINY_INPUT = "synthetic:frames=5,width=160,height=120,noise=none"


def dse_command(*args) -> list[str]:
    return [sys.executable, "-m", "knobfusion.dse", *map(str, args)]


def start_dse(*args, **kw) -> subprocess.Popen:
    return subprocess.Popen(dse_command(*args), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, env=dict(os.environ), **kw)


def run_dse(*args, timeout=240) -> subprocess.CompletedProcess:
    return subprocess.run(dse_command(*args), capture_output=True, text=True, timeout=timeout)


def sql(db, query, *params):
    """Rows of a read-only query ([] while the store does not exist yet)."""
    if not os.path.exists(db):
        return []
    with sqlite3.connect(f"file:{db}?mode=ro", uri=True, timeout=30) as conn:
        try:
            return conn.execute(query, params).fetchall()
        except sqlite3.OperationalError:  # tables not created yet
            return []


def wait_for(condition, timeout_s: float, what: str, proc=None):
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        value = condition()
        if value:
            return value
        if proc is not None and proc.poll() is not None:
            out, err = proc.communicate()
            raise AssertionError(f"the driver exited ({proc.returncode}) before {what}: {err}")
        time.sleep(0.05)
    raise AssertionError(f"timed out waiting for {what}")


def done_count(db, study) -> int:
    rows = sql(db, "SELECT COUNT(*) FROM dse_claims WHERE study = ? AND state = 'done'", study)
    return rows[0][0] if rows else 0
