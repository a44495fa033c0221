"""Designs that break a rule, do not run or time out become rows with their status and the
binary's message; the driver carries on and exits 0. Our rows load into the analysis."""
import sys

from dse_util import SPACES, TINY_INPUT, run_dse, sql
from knobfusion.analysis import results_schema as rs
from knobfusion.analysis.analyze import main as analyze_main
from knobfusion.dse.evaluate import classify_failure, row_from_report
from knobfusion.dse.space import load_space
from knobfusion.analysis.results_io import load_results

RAYCAST = "raycast:interpolate=1,refine=0,index_cache=1,hash_clcache=0,voxel_clcache=0," \
          "hardcode_size=0,use_wi=1,minmax=both,ray_vector=1"


def rows(db):
    return {r[0]: r[1:] for r in sql(db, "SELECT design, status, error, fit FROM results")}


def binary_without_rule(tmp_path, kf_binary, rule_id):
    """A wrapper of the binary whose exported knob spaces lack one rule, as an older binary's
    would: the Python side then lets a breaker through, and the real binary must refuse it."""
    wrapper = tmp_path / "knobfusion_without_rule"
    wrapper.write_text(f"""#!{sys.executable}
import json, subprocess, sys
args = sys.argv[1:]
done = subprocess.run([{str(kf_binary)!r}, *args], capture_output=True, text=True)
out = done.stdout
if args[:2] == ["knobs", "list"] and "--json" in args and done.returncode == 0:
    spaces = json.loads(out)
    for s in spaces:
        s["rules"] = [r for r in s["rules"] if r["id"] != {rule_id!r}]
    out = json.dumps(spaces)
sys.stdout.write(out)
sys.stderr.write(done.stderr)
sys.exit(done.returncode)
""")
    wrapper.chmod(0o755)
    return wrapper


def test_a_design_the_binary_rejects_is_recorded_invalid(tmp_path, kf_binary):
    space_file = SPACES / "depth_fusion_cpu.json"
    wrapper = binary_without_rule(tmp_path, kf_binary, "F1")  # lets an F1 breaker through
    s = load_space(space_file, str(wrapper))
    names = [k.name for k in s.knobs]
    fine = next(tuple(int(v) for v in d) for d in s.valid_values
                if d[names.index("xyz_loop")] == 1 and d[names.index("entryid_loop")] == 2)
    breaker = tuple(1 if n == "entryid_loop" else v for n, v in zip(names, fine))
    assert s.broken_rule(breaker) is None  # for this file, not for the binary
    listing = tmp_path / "designs.txt"
    listing.write_text(f"{s.canonical(breaker)}\n{s.canonical(fine)}\n")
    db = tmp_path / "dse.sqlite"
    r = run_dse("run", "--db", db, "--study", "f", "--space", space_file, "--method", "list",
                "--designs", listing, "--binary", wrapper, "--input", TINY_INPUT,
                "--frames", 3, "--no-progress", "--warm-cache")
    assert r.returncode == 0, r.stderr
    got = rows(db)
    status, error, fit = got[s.canonical(breaker)]
    assert status == rs.STATUS_INVALID and "breaks F1" in error and "invalid knob set" in error
    assert got[s.canonical(fine)][0] == rs.STATUS_OK


def test_runs_that_fail_or_time_out_are_recorded_run_failed(tmp_path, kf_binary):
    listing = tmp_path / "designs.txt"
    listing.write_text(RAYCAST + "\n")
    common = ("--space", SPACES / "raycasting_cpu.json", "--method", "list", "--designs",
              listing, "--binary", kf_binary, "--no-progress", "--warm-cache")
    missing = tmp_path / "no_such_sequence"
    db = tmp_path / "a.sqlite"
    r = run_dse("run", "--db", db, "--study", "a", "--input", missing, *common)
    assert r.returncode == 0, r.stderr
    status, error, _ = rows(db)[RAYCAST]
    assert status == rs.STATUS_RUN_FAILED and str(missing) in error
    db = tmp_path / "b.sqlite"
    r = run_dse("run", "--db", db, "--study", "b", "--input", TINY_INPUT, "--frames", 5,
                "--timeout", 0.05, *common)
    assert r.returncode == 0, r.stderr
    status, error, _ = rows(db)[RAYCAST]
    assert status == rs.STATUS_RUN_FAILED and error.startswith("timed out after 0.05 s")


def test_failures_do_not_stop_the_driver_and_rows_feed_the_analysis(tmp_path):
    db = tmp_path / "dse.sqlite"
    r = run_dse("run", "--db", db, "--study", "s", "--space", SPACES / "raycasting_cpu.json",
                "--method", "lhs", "-n", 30, "--fake", "0:4", "--no-progress")
    assert r.returncode == 0, r.stderr
    statuses = [s for (s,) in sql(db, "SELECT status FROM results")]
    assert len(statuses) == 30 and 0 < statuses.count(rs.STATUS_RUN_FAILED) < 30
    r = run_dse("export", "--db", db, "--csv", tmp_path / "r.csv", "--sqlite", tmp_path / "r.db")
    assert r.returncode == 0 and "wrote 30 rows" in r.stdout, r.stderr
    for f in ("r.csv", "r.db"):
        table = load_results([tmp_path / f]).table
        assert len(table) == 30 and set(table["study"]) == {"s"}
        assert table["knob_use_wi"].notna().all() and table["design"].str.startswith(
            "raycast:").all()
    assert analyze_main([str(tmp_path / "r.csv"), "--out", str(tmp_path / "report")]) == 0
    report = (tmp_path / "report" / "report.md").read_text()
    assert "### Ray Casting" in report and "kernel_ms_median" in report
    assert "cl_binary_bytes" in report  # the resource figure that varies


def test_messages_map_to_statuses():
    assert classify_failure("knobfusion: error: invalid knob set fusion:...: breaks F1: x") \
        == rs.STATUS_INVALID
    assert classify_failure("knob set raycast:... cannot run on this device: local memory") \
        == rs.STATUS_INVALID
    assert classify_failure("OpenCL: building fuse.cl with '-DKF_X=1' failed (-11):\nerror") \
        == rs.STATUS_BUILD_FAILED
    assert classify_failure("cannot open depth.txt") == rs.STATUS_RUN_FAILED


def test_a_report_without_the_kernel_is_a_run_failure():
    report = {"stages": {"raycast": {"count": 5, "mean_ms": 3.0, "median_ms": 2.0}},
              "speed": {"frames": 5}, "kernels": {}}
    row = row_from_report("raycasting", report)
    assert row["status"] == rs.STATUS_RUN_FAILED and "raycast" in row["error"]
    report["kernels"]["raycast"] = {"launches": 5, "total_ms": 10.0, "median_ms": 1.5,
                                    "binary_bytes": 1234, "build_ms": 80.0}
    row = row_from_report("raycasting", report)
    assert row["status"] == rs.STATUS_OK and row["kernel_ms"] == 2.0
    assert row["kernel_ms_median"] == 1.5 and row["cl_binary_bytes"] == 1234
    report["kernels"] = {"icp_terms": {"launches": 40, "total_ms": 80.0, "median_ms": 1.5}}
    report["stages"]["track"] = {"count": 4, "mean_ms": 30.0, "median_ms": 25.0}
    row = row_from_report("icp", report)  # 10 launches per tracked frame
    assert row["kernel_ms"] == 20.0 and row["kernel_ms_median"] is None
