"""A dataset in 7-Scenes layout, run straight from its folder: the first 100 frames of fr1/xyz
re-laid as frame-NNNNNN.depth.png (millimetres, 65535 for no reading), .color.png and .pose.txt
(T_W_C from the ground truth), with the camera from a camera.json or --camera."""
import json
import subprocess

import numpy as np
import pytest
from PIL import Image

from conftest import fr1_path

FRAMES = 100
ROS_DEFAULT = "525,525,319.5,239.5"  # fr1's depth is registered to this camera


def run(kf_binary, *args):
    return subprocess.run([str(kf_binary), "run", *map(str, args), "-q", "--no-mesh",
                           "--previews", "0"], capture_output=True, text=True, timeout=600)


def quaternion_matrix(qx, qy, qz, qw):
    x, y, z, w = qx, qy, qz, qw
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def lay_out_as_seven_scenes(fr1, folder):
    folder.mkdir()
    depth = [line.split() for line in (fr1 / "depth.txt").read_text().splitlines()
             if not line.startswith("#")][:FRAMES]
    rgb = [line.split() for line in (fr1 / "rgb.txt").read_text().splitlines()
           if not line.startswith("#")]
    rgb_t = np.array([float(t) for t, _ in rgb])
    gt = np.loadtxt(fr1 / "groundtruth.txt", comments="#")
    for i, (t, name) in enumerate(depth):
        raw = np.array(Image.open(fr1 / name)).astype(np.int64)
        mm = np.where(raw == 0, 65535, np.rint(raw / 5.0)).astype(np.uint16)
        Image.fromarray(mm).save(folder / f"frame-{i:06d}.depth.png")
        colour = rgb[int(np.argmin(np.abs(rgb_t - float(t))))][1]
        Image.open(fr1 / colour).convert("RGB").save(folder / f"frame-{i:06d}.color.png")
        row = gt[int(np.argmin(np.abs(gt[:, 0] - float(t))))]
        T = np.eye(4)
        T[:3, :3] = quaternion_matrix(*row[4:8])
        T[:3, 3] = row[1:4]
        np.savetxt(folder / f"frame-{i:06d}.pose.txt", T, fmt="%.9f")


@pytest.fixture(scope="module")
def seven_scenes(tmp_path_factory):
    fr1 = fr1_path()
    folder = tmp_path_factory.mktemp("7scenes") / "seq-01"
    lay_out_as_seven_scenes(fr1, folder)
    return fr1, folder


def test_a_seven_scenes_folder_runs_with_its_camera_json_and_ground_truth(kf_binary,
                                                                          seven_scenes, tmp_path):
    fr1, folder = seven_scenes
    fx, fy, cx, cy = map(float, ROS_DEFAULT.split(","))
    (folder / "camera.json").write_text(json.dumps({"fx": fx, "fy": fy, "cx": cx, "cy": cy}))
    try:
        r = run(kf_binary, folder, "--out", tmp_path / "7s", "--color")
        assert r.returncode == 0, r.stderr
        with_flag = run(kf_binary, folder, "--out", tmp_path / "flag", "--camera", ROS_DEFAULT)
        assert with_flag.returncode == 0, with_flag.stderr
    finally:
        (folder / "camera.json").unlink()
    report = json.loads((tmp_path / "7s" / "report.json").read_text())
    assert report["camera"]["source"] == str(folder / "camera.json")
    assert report["camera"]["fx"] == 262.5 and report["camera"]["width"] == 320  # halved
    assert report["camera"]["depth_units_per_metre"] == 1000
    ate = report["accuracy"]["ate"]["translation"]["rmse_m"]

    # Without colour: TUM's colour association would drop depth frames the re-laid folder has.
    tum = run(kf_binary, fr1, "--frames", FRAMES, "--out", tmp_path / "tum")
    assert tum.returncode == 0, tum.stderr
    tum_ate = json.loads((tmp_path / "tum" / "report.json").read_text())[
        "accuracy"]["ate"]["translation"]["rmse_m"]
    # Same frames; the depth rounded to millimetres, the ground truth the nearest pose.
    assert abs(ate - tum_ate) < 2e-3, (ate, tum_ate)
    a = np.loadtxt(tmp_path / "7s" / "trajectory.txt")
    b = np.loadtxt(tmp_path / "tum" / "trajectory.txt")
    assert len(a) == len(b) == FRAMES
    assert np.abs(a[:, 1:4] - b[:, 1:4]).max() < 5e-3

    flag_report = json.loads((tmp_path / "flag" / "report.json").read_text())
    assert flag_report["camera"]["source"] == f"--camera {ROS_DEFAULT}"
    # --camera gives the same camera as the file: the same trajectory (tracking is depth-only).
    c = np.loadtxt(tmp_path / "flag" / "trajectory.txt")
    assert np.abs(c[:, 1:4] - a[:, 1:4]).max() < 1e-6


def test_the_seven_scenes_default_camera_and_refusals(kf_binary, seven_scenes, tmp_path):
    _, folder = seven_scenes
    r = run(kf_binary, folder, "--frames", 5, "--out", tmp_path / "own")
    assert r.returncode == 0, r.stderr
    camera = json.loads((tmp_path / "own" / "report.json").read_text())["camera"]
    assert camera["source"].startswith("the 7-Scenes camera") and camera["fx"] == 292.5
    r = run(kf_binary, folder, "--out", tmp_path / "x", "--camera", "525,525,319.5")
    assert r.returncode != 0 and "--camera 525,525,319.5: 3 values" in r.stderr
    r = run(kf_binary, folder, "--out", tmp_path / "y", "--intrinsics", "freiburg1")
    assert r.returncode != 0 and "does not apply to 7-Scenes" in r.stderr
    r = run(kf_binary, "synthetic:frames=3", "--out", tmp_path / "z", "--camera", ROS_DEFAULT)
    assert r.returncode != 0 and "synthetic sequence" in r.stderr
