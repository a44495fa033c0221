"""`python -m knobfusion.analysis.analyze` and `knobfusion analyze`: reports, errors, exit codes."""
import os
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

from knobfusion.analysis.results_io import write_results_sqlite


def analyze(*args, env=None):
    return subprocess.run([sys.executable, "-m", "knobfusion.analysis.analyze", *map(str, args)],
                          capture_output=True, text=True, env=env, timeout=120)


@pytest.fixture
def room(shared_data):
    return shared_data / "seed_dse" / "de1" / "16.1" / "fr1_room_100"


def test_report_of_two_paper_kernels(room, tmp_path):
    out = tmp_path / "out"
    r = analyze(room / "icp_fpga.csv", room / "raycasting_fpga.csv", "--out", out)
    assert r.returncode == 0, r.stderr
    report = (out / "report.md").read_text()
    assert "## de1-fpga/16.1 / fr1_room_100" in report
    assert "### Ray Casting" in report and "### ICP" in report
    assert "HessianUnroll (+0.3" in report  # ICP's top throughput term
    figures = sorted(p.name for p in (out / "figures").iterdir())
    assert figures == ["de1_fpga_16.1_fr1_room_100_icp.png",
                       "de1_fpga_16.1_fr1_room_100_overview.png",
                       "de1_fpga_16.1_fr1_room_100_raycasting.png"]
    for f in (out / "figures").iterdir():
        assert 5_000 < f.stat().st_size < 150_000


def test_our_sqlite_results_without_fpga_figures(tmp_path):
    rng = np.random.default_rng(1)
    n = 24
    knob = np.arange(n) % 2
    rows = pd.DataFrame({
        "ID_x": [f"d{i}" for i in range(n)], "kernel": "raycasting", "device": "pocl-cpu",
        "benchmark": "tum_fr1_xyz", "status": ["ok"] * (n - 2) + ["build_failed"] * 2,
        "fit": ["Y"] * (n - 2) + ["N"] * 2, "knob_use_wi": knob, "knob_minmax": np.arange(n) % 3,
        "kernel_ms": 10.0 - 4 * knob + rng.uniform(0, 0.2, n),
        "cl_private_mem_bytes": 100 + 50 * knob, "ate": 0.02 + rng.uniform(0, 0.001, n)})
    write_results_sqlite(rows, tmp_path / "r.sqlite")
    r = analyze(tmp_path / "r.sqlite", "--out", tmp_path / "out")
    assert r.returncode == 0, r.stderr
    report = (tmp_path / "out" / "report.md").read_text()
    assert "| Ray Casting | 24 | 22 | kernel_ms |" in report
    assert "throughput (1/kernel_ms): 22 designs" in report and "UseWI (+" in report
    assert "cl_private_mem_bytes (bytes)" in report
    # No FPGA logic, so no Fig. 3 overview; the kernel's own figure is there.
    figures = sorted(p.name for p in (tmp_path / "out" / "figures").iterdir())
    assert figures == ["pocl_cpu_tum_fr1_xyz_raycasting.png"]


@pytest.mark.parametrize("args, message", [
    (["--kernel", "nonsense"], "no rows with kernel ['nonsense']"),
    (["--paper-table3"], "--paper-table3 needs the paper's DE1 fr1_room_100"),
])
def test_selection_errors(shared_data, tmp_path, args, message):
    icp = shared_data / "seed_dse" / "de1" / "16.1" / "fr1_desk_100" / "icp_fpga.csv"
    r = analyze(icp, "--out", tmp_path, *args)
    assert r.returncode == 1 and message in r.stderr


def test_bad_input_names_file_and_line(tmp_path):
    bad = tmp_path / "mine.csv"
    bad.write_text("ID_x,kernel,status,kernel_ms\nd0,icp,ok,1.5\nd1,icp,ok,fast\n")
    r = analyze(bad, "--out", tmp_path / "out")
    assert r.returncode == 1
    assert f"{bad}:3: kernel_ms: not a number: 'fast'" in r.stderr
    assert analyze("--out", tmp_path).returncode == 2  # argparse: RESULTS missing


def test_cpp_cli_forwards_arguments_and_exit_code(kf_binary, room, tmp_path):
    out = tmp_path / "out"
    r = subprocess.run([kf_binary, "analyze", room / "combined_fpga.csv", "--out", out],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert "### Combined" in (out / "report.md").read_text()
    r = subprocess.run([kf_binary, "analyze", "--help"], capture_output=True, text=True)
    assert r.returncode == 0 and "--paper-table3" in r.stdout
    r = subprocess.run([kf_binary, "analyze", "--out", out], capture_output=True, text=True)
    assert r.returncode == 2 and "RESULTS" in r.stderr
    env = dict(os.environ, KF_PYTHON=str(tmp_path / "no-python"))
    r = subprocess.run([kf_binary, "analyze", room, "--out", out], capture_output=True,
                       text=True, env=env)
    assert r.returncode == 1 and "scripts/setup_python.sh" in r.stderr
