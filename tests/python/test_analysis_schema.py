"""results_schema / results_io: the paper's seed CSVs and our own files load into one schema."""
import sqlite3

import numpy as np
import pandas as pd
import pytest

from knobfusion.analysis import objectives
from knobfusion.analysis import results_schema as rs
from knobfusion.analysis.results_io import (ResultsError, load_results, read_results_csv,
                                      read_results_sqlite, write_results_csv,
                                      write_results_sqlite)


@pytest.fixture
def room(shared_data):
    return shared_data / "seed_dse" / "de1" / "16.1" / "fr1_room_100"


def test_schema_names_are_unique_and_typed():
    names = [c.name for c in rs.COLUMNS]
    assert len(names) == len(set(names))
    assert {c.sql_type for c in rs.COLUMNS} == {"TEXT", "INTEGER", "REAL"}
    for required in rs.REQUIRED_COLUMNS:
        assert required in rs.COLUMN_BY_NAME
    ddl = rs.sqlite_create_table(["knob_xyz_loop"])
    assert '"knob_xyz_loop" REAL' in ddl and '"cl_local_mem_bytes" INTEGER' in ddl


def test_display_names_follow_the_paper_tables():
    expected = {"knob_xyz_loop": "XyzLoop", "knob_cache_voxels": "CacheVoxels",
                "knob_use_wi": "UseWI", "knob_voxel_clcache": "VoxelClcache",
                "knob_hash_clcache": "HashClcache", "knob_hessian_unroll": "HessianUnroll",
                "knob_nabla_sumtype": "NablaSumtype", "knob_xyz_loop_flat": "XyzLoopFlat",
                "knob_entryid_num_wi": "EntryIdNumWI", "knob_minmax": "Minmax",
                "knob_xyz_flat": "XyzFlat", "knob_voxel_out_unroll": "VoxelOutUnroll"}
    for column, name in expected.items():
        assert rs.KNOB_DISPLAY_NAMES[column] == name
    assert rs.knob_display_name("knob_new_thing") == "NewThing"


def test_room_csvs_load_with_counts_knobs_and_status(room):
    table = load_results([room]).table
    counts = table.groupby("kernel").size().to_dict()
    assert counts == {"baseline": 4, "combined": 40, "depth_fusion": 248, "icp": 124,
                      "raycasting": 70}
    for kernel, knobs in rs.PAPER_KNOBS.items():
        rows = table[table["kernel"] == kernel]
        present = [k for k in rs.knob_columns(rows.columns) if rows[k].notna().all()]
        assert set(present) == set(knobs), kernel
    fpga = table[table["kernel"] != "baseline"]
    assert set(fpga["device"]) == {"de1-fpga/16.1"} and set(fpga["benchmark"]) == {"fr1_room_100"}
    assert (table["status"] == rs.STATUS_OK).all() and (table["fit"] == "Y").all()
    assert table["Tracking2"].isna().all()  # the paper stores 0 for a timer that did not run
    assert table["ID_x"].str.match(r"^[a-z_]+\d+$").all()  # "../benchmarks/icp0" -> "icp0"
    assert table["logic"].dtype == np.float64 and table["ID_x"].dtype == object


def test_unfitted_designs_do_not_enter(shared_data):
    path = shared_data / "seed_dse" / "de1" / "16.1" / "inputs5" / "depth_fusion_fpga.csv"
    raw = pd.read_csv(path)
    table = read_results_csv(path)
    assert len(table) == len(raw) == 329
    unfit = table["fit"] == "N"
    assert unfit.sum() == (raw["fit"] == "N").sum() == 44
    assert (table.loc[unfit, "status"] == rs.STATUS_BUILD_FAILED).all()
    assert not objectives.usable(table, "standalone_ms")[unfit].any()
    assert table["standalone_ms"].isna().sum() == (raw["time"] == 999).sum()
    # No pipeline stages in these standalone runs: the kernel's own timer stands in.
    assert objectives.kernel_time_column(table, "depth_fusion") == "standalone_ms"


def test_failed_verification_is_invalid(shared_data):
    path = shared_data / "seed_dse" / "de1" / "14.1" / "inputs5" / "depth_fusion_cpu.csv"
    raw = pd.read_csv(path)
    table = read_results_csv(path)
    assert (table["status"] == rs.STATUS_INVALID).sum() == (raw["verif"] == "F").sum() > 0


def test_folders_skip_non_design_tables_but_explicit_files_fail(shared_data):
    loaded = load_results([shared_data / "seed_dse"])
    assert [p.endswith("DE5_DE1.csv") for p, _ in loaded.skipped] == [True]
    with pytest.raises(ResultsError, match="DE5_DE1.csv: not a design table"):
        load_results([shared_data / "seed_dse" / "DE5_DE1.csv"])


def _our_rows(n=4):
    return pd.DataFrame({
        "ID_x": [f"d{i}" for i in range(n)], "kernel": "depth_fusion", "device": "test-cl",
        "benchmark": "synthetic", "timestamp": "2024-01-01T00:00:00Z", "status": "ok",
        "fit": "Y", "kernel_ms": np.linspace(1, 2, n), "cl_local_mem_bytes": [0, 512, 1024, 0][:n],
        "knob_xyz_loop": [0, 1, 0, 1][:n], "ate": 0.02})


def test_our_csv_and_sqlite_round_trip(tmp_path):
    rows = _our_rows()
    write_results_csv(rows, tmp_path / "r.csv")
    back = read_results_csv(tmp_path / "r.csv")
    assert list(back.columns) == [c.name for c in rs.COLUMNS] + ["knob_xyz_loop"]
    assert back["kernel_ms"].tolist() == rows["kernel_ms"].tolist()
    assert back["cl_local_mem_bytes"].dtype == "Int64"
    db = tmp_path / "r.sqlite"
    write_results_sqlite(rows, db)
    write_results_sqlite(rows.assign(ID_x="e", knob_cache_voxels=2.0), db)  # new knob column
    table = read_results_sqlite(db)
    assert len(table) == 8 and table["knob_cache_voxels"].isna().sum() == 4
    pd.testing.assert_series_equal(table["kernel_ms"][:4], back["kernel_ms"])


@pytest.mark.parametrize("edit, message", [
    (lambda d: d.assign(kernel_ms=["1", "x", "2", "3"]), r"r.csv:3: kernel_ms: not a number"),
    (lambda d: d.assign(status=["ok", "ok", "ok", "crashed"]), r"r.csv:5: status: must be one"),
    (lambda d: d.assign(fit="maybe"), r"r.csv:2: fit: must be Y or N"),
    (lambda d: d.assign(cl_local_mem_bytes=[0, 1.5, 0, 0]), r"r.csv:3: .*not an integer"),
    (lambda d: d.assign(colour="red"), r"r.csv:1: unknown columns \['colour'\]"),
    (lambda d: d.drop(columns=["status"]), r"r.csv:1: missing required columns \['status'\]"),
    (lambda d: d.assign(ID_x=["a", None, "c", "d"]), r"r.csv:3: ID_x: empty design name"),
])
def test_bad_rows_name_file_line_and_field(tmp_path, edit, message):
    edit(_our_rows()).to_csv(tmp_path / "r.csv", index=False)
    with pytest.raises(ResultsError, match=message):
        read_results_csv(tmp_path / "r.csv")


def test_unreadable_files_are_reported(tmp_path):
    (tmp_path / "empty.csv").write_text("")
    with pytest.raises(ResultsError, match="empty.csv: empty file"):
        read_results_csv(tmp_path / "empty.csv")
    (tmp_path / "weird_fpga.csv").write_text("ID_x,knob_a\nd0,1\n")
    with pytest.raises(ResultsError, match="cannot tell the kernel"):
        read_results_csv(tmp_path / "weird_fpga.csv")
    (tmp_path / "junk.sqlite").write_bytes(b"not a database at all" * 10)
    with pytest.raises(ResultsError, match="junk.sqlite: not a readable SQLite"):
        read_results_sqlite(tmp_path / "junk.sqlite")
    with sqlite3.connect(tmp_path / "other.db") as db:
        db.execute("CREATE TABLE other (x)")
    with pytest.raises(ResultsError, match="no table 'results'"):
        read_results_sqlite(tmp_path / "other.db")
    with pytest.raises(ResultsError, match="no such file"):
        load_results([tmp_path / "missing.csv"])
