"""`knobfusion run` end to end on a tiny synthetic input, and its errors."""
import json
import subprocess

import numpy as np
import pytest

TINY = "synthetic:frames=12,width=160,height=120,noise=none"


def run(kf_binary, *args):
    return subprocess.run([str(kf_binary), *map(str, args)], capture_output=True, text=True, timeout=300)


def read_tum(path):
    return np.array([[float(x) for x in l.split()] for l in path.read_text().splitlines() if l and l[0] != "#"])


def test_run_writes_every_output(kf_binary, tmp_path):
    r = run(kf_binary, "run", TINY, "--out", tmp_path, "--quiet")
    assert r.returncode == 0, r.stderr
    for name in ["trajectory.txt", "groundtruth.txt", "mesh.ply", "render.png", "report.json", "frames.csv"]:
        assert (tmp_path / name).stat().st_size > 0, name
    assert len(list((tmp_path / "depth_previews").glob("*.png"))) == 3
    report = json.loads((tmp_path / "report.json").read_text())
    assert report["frames"]["fused"] == 12
    assert report["accuracy"]["ate"]["translation"]["rmse_m"] < 0.01
    for stage in ["preprocess", "track", "allocate", "fuse", "raycast"]:
        assert report["stages"][stage]["median_ms"] > 0, stage
    assert report["settings"]["map"]["voxel_size_m"] == pytest.approx(0.01)
    assert len(read_tum(tmp_path / "trajectory.txt")) == 12


def test_opencl_backend_gives_the_cpu_trajectory(kf_binary, tmp_path):
    cpu, cl, fast = tmp_path / "cpu", tmp_path / "cl", tmp_path / "fast"
    assert run(kf_binary, "run", TINY, "--out", cpu, "--quiet", "--no-mesh").returncode == 0
    # The default designs: the scalar kernels, closest to the CPU backend.
    r = run(kf_binary, "run", TINY, "--out", cl, "--quiet", "--no-mesh", "--backend", "opencl",
            "--preset", "default")
    if "no OpenCL platform" in r.stderr:
        pytest.skip("no OpenCL device")
    assert r.returncode == 0, r.stderr
    a, b = read_tum(cpu / "trajectory.txt"), read_tum(cl / "trajectory.txt")
    assert np.abs(a[:, 1:4] - b[:, 1:4]).max() < 1e-3
    report = json.loads((cl / "report.json").read_text())
    assert report["kernels"]["fuse"]["launches"] == 12
    assert report["kernels"]["icp_terms"]["launches"] > 12
    assert "fusion:" in report["backends"]["details"]
    # Without --preset: the device type's (PoCL is a CPU device: cpu-fast), named in the report;
    # its vector reductions sum in another order, so the poses agree less tightly.
    r = run(kf_binary, "run", TINY, "--out", fast, "--quiet", "--no-mesh", "--backend", "opencl")
    assert r.returncode == 0, r.stderr
    report = json.loads((fast / "report.json").read_text())
    device_type = "cpu-fast" if "(cpu," in run(kf_binary, "devices").stdout else "gpu"
    assert f"preset {device_type};" in report["backends"]["details"]
    c = read_tum(fast / "trajectory.txt")
    assert np.abs(a[:, 1:4] - c[:, 1:4]).max() < 5e-3


def test_a_preset_that_contradicts_the_settings_is_refused(kf_binary, tmp_path):
    config = tmp_path / "config.json"
    config.write_text(json.dumps({"backend": {"map": "opencl", "preset": "fpga-de1-like"}}))
    r = run(kf_binary, "run", TINY, "--out", tmp_path / "o", "--quiet", "--config", config)
    if "no OpenCL platform" in r.stderr:
        pytest.skip("no OpenCL device")
    assert r.returncode != 0
    assert "preset 'fpga-de1-like' sets raycast interpolate=0" in r.stderr
    assert "raycast.interpolate = 1" in r.stderr
    # With the settings the preset's algorithm needs, it runs.
    r = run(kf_binary, "run", TINY, "--out", tmp_path / "o", "--quiet", "--config", config,
            "--no-interpolate", "--no-refine", "--icp-nearest-points", "--frames", "3")
    assert r.returncode == 0, r.stderr


def test_combined_kernel_runs(kf_binary, tmp_path):
    r = run(kf_binary, "run", TINY, "--out", tmp_path, "--quiet", "--no-mesh", "--combined")
    assert r.returncode == 0, r.stderr
    report = json.loads((tmp_path / "report.json").read_text())
    assert report["stages"]["combined"]["count"] == 12
    assert "raycast" not in report["stages"]
    assert report["accuracy"]["ate"]["translation"]["rmse_m"] < 0.02


def test_missing_dataset_is_a_clear_error(kf_binary, tmp_path):
    r = run(kf_binary, "run", tmp_path / "nope", "--out", tmp_path / "o", "--quiet")
    assert r.returncode == 1
    assert "nope" in r.stderr


def test_bad_config_names_the_key(kf_binary, tmp_path):
    (tmp_path / "c.json").write_text('{"icp": {"huber": 1}}')
    r = run(kf_binary, "run", TINY, "--out", tmp_path / "o", "--config", tmp_path / "c.json", "--quiet")
    assert r.returncode == 1
    assert "icp.huber" in r.stderr


def test_invalid_knob_set_names_the_rule(kf_binary, tmp_path):
    r = run(kf_binary, "run", TINY, "--out", tmp_path, "--quiet", "--backend", "opencl",
            "--knobs-fusion", "xyz_loop=wi,entryid_loop=wi")
    if "no OpenCL platform" in r.stderr:
        pytest.skip("no OpenCL device")
    assert r.returncode == 1
    assert "F1" in r.stderr
    r = run(kf_binary, "knobs", "validate", "icp", "shift_register=8")
    assert r.returncode == 1 and "I1" in r.stderr


def test_synth_export_reads_back_as_tum(kf_binary, tmp_path):
    r = run(kf_binary, "synth", "--out", tmp_path / "seq", "--frames", "5")
    assert r.returncode == 0, r.stderr
    r = run(kf_binary, "run", tmp_path / "seq", "--out", tmp_path / "o", "--quiet", "--no-mesh", "--poses", "gt")
    assert r.returncode == 0, r.stderr
    assert json.loads((tmp_path / "o" / "report.json").read_text())["frames"]["fused"] == 5


def supported_simd_targets(kf_binary):
    r = run(kf_binary, "info")
    assert r.returncode == 0, r.stderr
    line = next(l for l in r.stdout.splitlines() if l.startswith("SIMD target:"))
    return line.split("this CPU runs: ")[1].split(" (")[0].split(", ")


def test_every_simd_target_gives_the_same_trajectory(kf_binary, tmp_path):
    targets = supported_simd_targets(kf_binary)
    assert targets[:2] == ["scalar", "baseline"]
    trajectories = {}
    for target in targets:
        out = tmp_path / target
        r = run(kf_binary, "run", TINY, "--out", out, "--quiet", "--no-mesh", "--previews", 0, "--simd", target)
        assert r.returncode == 0, r.stderr
        report = json.loads((out / "report.json").read_text())
        assert report["simd"]["target"] == target
        trajectories[target] = read_tum(out / "trajectory.txt")
    for target, t in trajectories.items():
        assert np.abs(t[:, 1:8] - trajectories["scalar"][:, 1:8]).max() <= 1e-4, target


def test_simd_target_from_the_environment_and_bad_values(kf_binary, tmp_path):
    r = subprocess.run([str(kf_binary), "info"], capture_output=True, text=True, env={"KF_SIMD": "scalar"})
    assert r.returncode == 0 and "SIMD target: scalar" in r.stdout, r.stdout + r.stderr
    r = subprocess.run([str(kf_binary), "info"], capture_output=True, text=True, env={"KF_SIMD": "avx1024"})
    assert r.returncode == 1 and "KF_SIMD" in r.stderr and "avx1024" in r.stderr, r.stderr
    r = run(kf_binary, "run", TINY, "--out", tmp_path, "--quiet", "--simd", "sse9")
    assert r.returncode != 0 and "sse9" in r.stderr
