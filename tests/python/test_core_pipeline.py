"""knobfusion's Python API on the C++ core: the same trajectory as the CLI, bad arrays and
settings refused by name, any strides, threads, mesh / render / report."""
import json
import subprocess
import sys
import threading

import numpy as np
import pytest

import knobfusion as kf
from conftest import REPO

SYNTHETIC = "synthetic:frames=30"


def run_cli(kf_binary, dataset, frames, out):
    r = subprocess.run([kf_binary, "run", str(dataset), "--frames", str(frames), "--out",
                        str(out), "--quiet", "--no-mesh", "--previews", "0"],
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    return json.loads((out / "report.json").read_text())


def fuse(dataset, frames=None, **pipeline_args):
    slam = kf.Pipeline(kf.Config(), dataset.intrinsics, **pipeline_args)
    results = [slam.process(f.depth, timestamp=f.timestamp,
                            ground_truth_T_W_C=f.ground_truth_T_W_C)
               for f, _ in zip(dataset, range(frames or len(dataset)))]
    return slam, results


def test_100_frames_of_fr1_xyz_track_as_the_cli_does(kf_binary, shared_data, tmp_path):
    data = kf.open_dataset(shared_data / "tum_fr1_xyz")
    cli = run_cli(kf_binary, shared_data / "tum_fr1_xyz", 100, tmp_path)
    slam, results = fuse(data, 100)
    assert all(r.fused for r in results)
    ate = kf.eval.ate(slam.trajectory, data.ground_truth)
    want = cli["accuracy"]["ate"]["translation"]["rmse_m"]
    assert abs(ate["translation"]["rmse_m"] - want) < 1e-9
    cli_poses = np.loadtxt(tmp_path / "trajectory.txt")
    assert len(cli_poses) == 100
    assert np.abs(slam.trajectory.poses[:, :3, 3] - cli_poses[:, 1:4]).max() < 1e-8  # 9 decimals
    slam.trajectory.save_tum(tmp_path / "ours.txt")
    assert (tmp_path / "ours.txt").read_text() == (tmp_path / "trajectory.txt").read_text()
    again = kf.Trajectory.load_tum(tmp_path / "trajectory.txt")
    assert np.abs(again.poses - slam.trajectory.poses).max() < 1e-8


def test_uint16_depth_with_a_scale_equals_metres(shared_data):
    data = kf.open_dataset("synthetic:frames=3")
    a = kf.Pipeline(None, data.intrinsics)
    b = kf.Pipeline(None, data.intrinsics, depth_scale_m=0.001)
    for f in data:
        millimetres = np.round(f.depth * 1000).astype(np.uint16)
        ra = a.process(millimetres.astype(np.float32) / 1000, timestamp=f.timestamp)
        rb = b.process(millimetres, timestamp=f.timestamp)
        assert np.array_equal(ra.T_W_C, rb.T_W_C) and ra.valid_pixels == rb.valid_pixels


def test_any_strides_give_the_same_frames():
    data = kf.open_dataset(SYNTHETIC)
    plain, strided = kf.Pipeline(None, data.intrinsics), kf.Pipeline(None, data.intrinsics)
    for f, _ in zip(data, range(8)):
        big = np.zeros((f.depth.shape[1], f.depth.shape[0]), np.float32).T  # Fortran order
        big[:] = f.depth
        assert not big.flags.c_contiguous
        a = plain.process(f.depth, timestamp=f.timestamp)
        b = strided.process(big, timestamp=f.timestamp)
        assert np.array_equal(a.T_W_C, b.T_W_C)
    assert np.array_equal(plain.model_points(), strided.model_points(), equal_nan=True)


def test_bad_arrays_are_refused_by_name():
    data = kf.open_dataset(SYNTHETIC)
    slam = kf.Pipeline(None, data.intrinsics)
    good = data[0].depth
    h, w = good.shape
    cases = [
        (good.astype(np.int32), TypeError, "depth: dtype must be uint16"),
        (good.tolist(), TypeError, "depth: expected a numpy array, got list"),
        (good[:-1], ValueError, f"depth: shape ({h - 1}, {w}) does not match the intrinsics"),
        (good[None], ValueError, "depth: shape (1, "),
        (np.zeros(3, np.float32), ValueError, "depth: shape (3,)"),
    ]
    for depth, error, message in cases:
        with pytest.raises(error) as e:
            slam.process(depth)
        assert message in str(e.value)
    with pytest.raises(TypeError, match="color: dtype must be uint8"):
        slam.process(good, np.zeros((h, w, 3), np.float32))
    with pytest.raises(ValueError, match=r"color: shape \(.*\) does not match"):
        slam.process(good, np.zeros((h, w, 4), np.uint8))
    with pytest.raises(ValueError, match="depth_scale_m"):
        slam.process(np.zeros((h, w), np.uint16), depth_scale_m=-1)
    with pytest.raises(ValueError, match="timestamp: must be finite"):
        slam.process(good, timestamp=float("nan"))
    with pytest.raises(ValueError, match="ground_truth_T_W_C: not a rigid transform"):
        slam.process(good, ground_truth_T_W_C=np.ones((4, 4)))
    assert slam.frames == 0  # nothing of the refused calls reached the pipeline
    nan = good.copy()
    nan[:10] = np.nan
    r = slam.process(nan)  # NaN is "no reading", counted
    assert r.invalid_readings == np.count_nonzero(good[:10] >= 0) and slam.frames == 1


def test_bad_intrinsics_and_settings_are_refused_by_name():
    with pytest.raises(ValueError, match="fx: must be finite"):
        kf.Intrinsics(320, 240, float("nan"), 500, 160, 120)
    with pytest.raises(ValueError, match="width, height: must be positive"):
        kf.Intrinsics(0, 240, 500, 500, 160, 120)
    with pytest.raises(ValueError, match="icp.no_such_setting"):
        kf.Config({"icp": {"no_such_setting": 1}})
    with pytest.raises(ValueError, match="map.voxel_size_m"):
        kf.Config({"map": {"voxel_size_m": "big"}})
    K = kf.Intrinsics(320, 240, 260, 260, 160, 120)
    with pytest.raises(ValueError, match="backend: 'gpu' is not one of cpu, opencl"):
        kf.Pipeline(None, K, backend="gpu")
    with pytest.raises(ValueError, match="knobs: 'warp' is not a kernel"):
        kf.Pipeline(None, K, knobs={"warp": "x=1"})
    with pytest.raises(TypeError, match="intrinsics"):
        kf.Pipeline(None, "320x240")


def test_config_round_trips_and_matches_the_report():
    cfg = kf.Config({"icp": {"num_levels": 3}, "map": {"max_weight": 50}})
    assert cfg["icp.num_levels"] == 3 and cfg["map.max_weight"] == 50
    assert kf.Config.from_json(cfg.to_json()) == cfg == kf.Config.from_dict(cfg.to_dict())
    assert cfg.replace({"icp": {"num_levels": 4}})["icp.num_levels"] == 4
    data = kf.open_dataset("synthetic:frames=3")
    slam = kf.Pipeline(cfg, data.intrinsics)
    for f in data:
        slam.process(f.depth, timestamp=f.timestamp)
    report = slam.report()
    assert report["settings"] == cfg.to_dict()
    assert report["frames"]["attempted"] == 3 and report["frames"]["fused"] == 3


def test_two_pipelines_in_two_threads_give_what_they_give_alone():
    data = kf.open_dataset(SYNTHETIC)
    frames = list(data)
    alone = [fuse(data)[0].trajectory.poses for _ in range(2)]
    got = [None, None]

    def work(i):
        slam = kf.Pipeline(None, data.intrinsics)
        for f in frames:
            slam.process(f.depth, timestamp=f.timestamp)
        got[i] = slam.trajectory.poses

    threads = [threading.Thread(target=work, args=(i,)) for i in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert np.array_equal(got[0], alone[0]) and np.array_equal(got[1], alone[1])


def test_save_and_load_map_go_on_where_the_run_stopped(tmp_path):
    data = kf.open_dataset(SYNTHETIC)
    frames = list(data)
    whole, _ = fuse(data)
    first = kf.Pipeline(None, data.intrinsics)
    for f in frames[:15]:
        first.process(f.depth, timestamp=f.timestamp)
    first.save_map(tmp_path / "m.kfmap")
    resumed = kf.Pipeline(None, data.intrinsics)
    state = resumed.load_map(tmp_path / "m.kfmap")
    assert state["frames"] == 15 and np.array_equal(state["T_W_C"], first.trajectory.poses[-1])
    for f in frames[15:]:
        resumed.process(f.depth, timestamp=f.timestamp)
    assert np.abs(resumed.trajectory.poses - whole.trajectory.poses[15:]).max() < 1e-6
    (tmp_path / "bad.kfmap").write_bytes((tmp_path / "m.kfmap").read_bytes()[:5000])
    fresh = kf.Pipeline(None, data.intrinsics)
    with pytest.raises(ValueError, match="bad.kfmap: truncated"):
        fresh.load_map(tmp_path / "bad.kfmap")
    other = kf.Pipeline({"map": {"voxel_size_m": 0.02}}, data.intrinsics)
    with pytest.raises(ValueError, match="map.voxel_size_m = 0.01, this run has 0.02"):
        other.load_map(tmp_path / "m.kfmap")


def test_one_pipeline_refuses_a_second_thread_while_busy():
    data = kf.open_dataset("synthetic:frames=2")
    slam = kf.Pipeline(None, data.intrinsics)
    slam._busy.acquire()  # as while another thread is inside process()
    try:
        with pytest.raises(RuntimeError, match="in use by another thread"):
            slam.process(data[0].depth)
    finally:
        slam._busy.release()
    assert slam.process(data[0].depth).fused


def test_mesh_render_and_model_maps(tmp_path):
    data = kf.open_dataset(SYNTHETIC)
    slam, _ = fuse(data, 10)
    mesh = slam.extract_mesh()
    assert mesh.vertices.shape[1] == 3 and mesh.vertices.dtype == np.float32
    assert mesh.triangles.shape[1] == 3 and len(mesh.triangles) > 1000
    assert mesh.triangles.max() < len(mesh.vertices)
    slam.save_mesh(tmp_path / "m.ply")
    assert (tmp_path / "m.ply").read_bytes().startswith(b"ply\n")
    h, w = data[0].depth.shape
    assert slam.render().shape == (h, w, 4) and slam.render().dtype == np.uint8
    assert slam.render(slam.trajectory.poses[0]).shape == (h, w, 4)
    points = slam.model_points()
    assert points.shape == (h, w, 3) and np.isfinite(points).all(axis=2).mean() > 0.5


def test_the_analysis_and_the_dse_import_without_the_compiled_module(tmp_path):
    code = ("import knobfusion, knobfusion.analysis.results_schema, knobfusion.dse.space\n"
            "try:\n    knobfusion.Pipeline\nexcept ImportError as e:\n    print('ImportError', e)\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                       env={"PYTHONPATH": str(REPO / "python"), "PATH": "/usr/bin:/bin"},
                       timeout=120)
    assert r.returncode == 0, r.stderr
    assert "ImportError" in r.stdout and "pip install ." in r.stdout
