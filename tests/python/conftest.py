"""Shared fixtures: where the built binary and the shared data are."""
import functools
import os
import pathlib
import subprocess

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]


def binary_path() -> pathlib.Path:
    path = pathlib.Path(os.environ.get("KF_BINARY", REPO / "build" / "knobfusion"))
    if not path.exists():
        pytest.fail(f"knobfusion binary not found at {path}; build first (scripts/setup.sh)")
    return path


@functools.lru_cache(maxsize=None)
def data_dir() -> pathlib.Path:
    """The shared data folder the binary reads: $KF_DATA_DIR, else its built-in default."""
    out = subprocess.run([str(binary_path()), "info", "--data-dir"], capture_output=True,
                         text=True, timeout=60, check=True).stdout
    return pathlib.Path(out.strip())


@pytest.fixture
def kf_binary() -> pathlib.Path:
    return binary_path()


@pytest.fixture
def shared_data() -> pathlib.Path:
    return data_dir()


def fr1_path() -> pathlib.Path:
    """fr1/xyz in the shared data; skips the test when it is not there."""
    path = data_dir() / "tum_fr1_xyz"
    if not (path / "depth.txt").exists():
        pytest.skip(f"fr1/xyz not found at {path}")
    return path


@pytest.fixture
def fr1() -> pathlib.Path:
    return fr1_path()
