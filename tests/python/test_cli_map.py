"""`knobfusion run --save-map / --load-map`: a run saved part-way and resumed from the file
reaches the trajectory of an uninterrupted run; bad map files are refused by name."""
import subprocess

import numpy as np


def run(kf_binary, *args):
    r = subprocess.run([str(kf_binary), "run", *map(str, args), "--quiet", "--no-mesh",
                        "--previews", "0"], capture_output=True, text=True, timeout=600)
    return r


def test_a_run_resumed_from_its_saved_map_follows_the_uninterrupted_one(kf_binary, shared_data,
                                                                        tmp_path):
    fr1 = shared_data / "tum_fr1_xyz"
    whole = run(kf_binary, fr1, "--frames", 120, "--out", tmp_path / "whole")
    first = run(kf_binary, fr1, "--frames", 60, "--out", tmp_path / "first", "--save-map",
                tmp_path / "at60.kfmap")
    rest = run(kf_binary, fr1, "--first", 60, "--frames", 60, "--out", tmp_path / "rest",
               "--load-map", tmp_path / "at60.kfmap")
    for r in (whole, first, rest):
        assert r.returncode == 0, r.stderr
    uninterrupted = np.loadtxt(tmp_path / "whole" / "trajectory.txt")
    resumed = np.loadtxt(tmp_path / "rest" / "trajectory.txt")
    assert len(resumed) == 60 and np.array_equal(resumed[:, 0], uninterrupted[60:, 0])
    # The issue asks 1e-4 m; the map file keeps the last frame's visible list, so the resumed
    # run casts the same model and tracks the same poses (equal to the file's 9 decimals here).
    assert np.abs(resumed[:, 1:] - uninterrupted[60:, 1:]).max() < 1e-6


def test_bad_map_files_and_pose_are_refused(kf_binary, tmp_path):
    junk = tmp_path / "junk.kfmap"
    junk.write_bytes(b"not a map at all, just some bytes")
    r = run(kf_binary, "synthetic:frames=3", "--out", tmp_path / "a", "--load-map", junk)
    assert r.returncode != 0 and "junk.kfmap: not a knobfusion map file" in r.stderr
    r = run(kf_binary, "synthetic:frames=3", "--out", tmp_path / "b", "--initial-pose",
            0, 0, 0, 0, 0, 0, 1)
    assert r.returncode != 0 and "--initial-pose is the pose to go on from" in r.stderr
    saved = run(kf_binary, "synthetic:frames=3", "--out", tmp_path / "c", "--save-map",
                tmp_path / "s.kfmap")
    assert saved.returncode == 0, saved.stderr
    r = run(kf_binary, "synthetic:frames=3", "--out", tmp_path / "d", "--load-map",
            tmp_path / "s.kfmap", "--voxel-size", 0.02)
    assert r.returncode != 0 and "map.voxel_size_m = 0.01, this run has 0.02" in r.stderr
    r = run(kf_binary, "synthetic:frames=3", "--out", tmp_path / "e", "--load-map",
            tmp_path / "s.kfmap", "--initial-pose", 0, 0, 0, 0, 0, 0, 2)
    assert r.returncode != 0 and "not of unit length" in r.stderr
