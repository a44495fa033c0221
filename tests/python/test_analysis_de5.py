"""The paper's DE5 result files (results/de5/16.1/fr1_desk_200/ in its release) in their shape:
per-kernel device-time columns, multi-kernel designs with anonymous param_* knob columns, and
columns the schema does not know (kept and reported once, never fatal)."""
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

from knobfusion.analysis import objectives
from knobfusion.analysis import results_schema as rs
from knobfusion.analysis.results_io import load_results


@pytest.fixture
def de5(shared_data, tmp_path):
    """A DE5 folder made from the DE1 files of fr1_room_100 with the DE5 files' extra columns."""
    room = shared_data / "seed_dse" / "de1" / "16.1" / "fr1_room_100"
    folder = tmp_path / "de5" / "16.1" / "fr1_desk_200"
    folder.mkdir(parents=True)
    rng = np.random.default_rng(5)
    icp = pd.read_csv(room / "icp_fpga.csv")
    icp["Tracking1_Kernel"] = icp["Tracking1"] * 0.8  # the kernel alone: under its stage
    icp.to_csv(folder / "icp_fpga.csv", index=False)
    combined = pd.read_csv(room / "combined_fpga.csv")
    combined["Fusion_integrate_Kernel"] = combined["Fusion_integrate"] * 0.9
    combined.to_csv(folder / "combined_fpga.csv", index=False)
    n = 40
    multi = pd.DataFrame({"ID_x": [f"../benchmarks/combined_icp{i}" for i in range(n)]})
    for p in range(38):
        multi[f"param_{p}"] = rng.integers(0, 3, n)
    for c in ("logic", "mem", "ram", "dsp"):
        multi[c] = rng.integers(1000, 90000, n)
    multi["fit"] = "Y"
    multi["Tracking1"] = rng.uniform(300, 500, n)
    multi["Tracking1_Kernel"] = multi["Tracking1"] * 0.7
    multi["Raycast_CreateICPMaps_Kernel"] = rng.uniform(50, 80, n)
    multi["Fusion_integrate_Kernel"] = rng.uniform(100, 200, n)
    multi["Total_time"] = multi["Tracking1"] + 400
    multi["Board_Temperature"] = rng.uniform(40, 60, n)  # a column no schema knows
    multi["ate"] = rng.uniform(0.02, 0.03, n)
    multi.to_csv(folder / "combined_icp_fpga.csv", index=False)
    multi.rename(columns=lambda c: c.replace("combined_icp", "dfrcicp")).assign(
        ID_x=[f"../benchmarks/dfrcicp{i}" for i in range(n)]).to_csv(
        folder / "depth_fusion_raycasting_icp_fpga.csv", index=False)
    return tmp_path / "de5"


def test_de5_files_load_with_their_kernel_times_and_extras(de5):
    loaded = load_results([de5])
    t = loaded.table
    assert set(t["kernel"]) == {"icp", "combined", "combined_icp", "depth_fusion_raycasting_icp"}
    assert set(t["device"]) == {"de5-fpga/16.1"} and set(t["benchmark"]) == {"fr1_desk_200"}
    icp = t[t["kernel"] == "icp"]
    assert objectives.kernel_time_column(icp, "icp") == "Tracking1_Kernel"
    combined = t[t["kernel"] == "combined"]
    assert objectives.kernel_time_column(combined, "combined") == "Fusion_integrate_Kernel"
    multi = t[t["kernel"] == "combined_icp"]
    assert len(multi) == 40 and objectives.kernel_time_column(multi, "combined_icp") == \
        "Total_time"
    assert all(f"knob_{p}" in t.columns for p in range(38))
    assert multi["knob_37"].notna().all()
    assert list(loaded.unknown_columns) == ["Board_Temperature"]  # once, though in two files
    assert loaded.unknown_columns["Board_Temperature"].endswith("combined_icp_fpga.csv")
    assert t["Board_Temperature"].notna().sum() == 80
    assert "Board_Temperature (first in combined_icp_fpga.csv)" in \
        loaded.unknown_columns_note()


def test_analyze_reports_de5_files_and_names_the_extras_once(de5, tmp_path):
    r = subprocess.run([sys.executable, "-m", "knobfusion.analysis", str(de5), "--out",
                        str(tmp_path / "report")], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    assert r.stderr.count("Board_Temperature") == 1
    report = (tmp_path / "report" / "report.md").read_text()
    assert "Combined + ICP" in report and "Board_Temperature" in report


def test_our_own_files_still_refuse_unknown_columns(tmp_path):
    path = tmp_path / "ours.csv"
    pd.DataFrame({"ID_x": ["a"], "kernel": ["icp"], "status": [rs.STATUS_OK],
                  "Board_Temperature": [1.0]}).to_csv(path, index=False)
    with pytest.raises(ValueError, match="unknown columns \\['Board_Temperature'\\]"):
        load_results([path])
