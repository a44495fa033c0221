"""`--record DIR` writes what was fused as a TUM-layout folder with its camera.json, which
replays to the same trajectory; the live OpenNI2 source without a camera fails with a message,
never a crash."""
import json
import subprocess
import time

import numpy as np

from server_util import ServeProcess

SYNTHETIC = "synthetic:frames=30,noise=none"


def kf(kf_binary, *args):
    return subprocess.run([str(kf_binary), *map(str, args)], capture_output=True, text=True,
                          timeout=300)


def test_a_recording_replays_like_the_session(kf_binary, tmp_path):
    rec = tmp_path / "rec"
    r = kf(kf_binary, "run", SYNTHETIC, "--out", tmp_path / "live", "--record", rec, "-q",
           "--no-mesh", "--previews", 0, "--color")
    assert r.returncode == 0, r.stderr
    assert len(list((rec / "depth").glob("*.png"))) == 30
    assert len(list((rec / "rgb").glob("*.png"))) == 30
    camera = json.loads((rec / "camera.json").read_text())
    assert (camera["width"], camera["fx"], camera["depth_scale"]) == (320, 262.5, 5000)

    r = kf(kf_binary, "run", rec, "--full-resolution", "--out", tmp_path / "replay", "-q",
           "--no-mesh", "--previews", 0, "--color")
    assert r.returncode == 0, r.stderr
    report = json.loads((tmp_path / "replay" / "report.json").read_text())
    assert report["camera"]["source"] == str(rec / "camera.json")
    live = np.loadtxt(tmp_path / "live" / "trajectory.txt")
    replay = np.loadtxt(tmp_path / "replay" / "trajectory.txt")
    assert live.shape == replay.shape
    np.testing.assert_allclose(replay[:, 0], live[:, 0], atol=1e-6)
    # Depth is stored in TUM's 0.2 mm units.
    assert np.abs(replay[:, 1:4] - live[:, 1:4]).max() < 2e-3

    again = kf(kf_binary, "run", SYNTHETIC, "--out", tmp_path / "b", "--record", rec, "-q")
    assert again.returncode != 0 and "already holds a recording" in again.stderr


def test_the_live_camera_without_a_device_is_a_clear_error(kf_binary, tmp_path):
    r = kf(kf_binary, "run", "openni2://", "--out", tmp_path / "o")
    assert r.returncode != 0 and "a live camera needs --frames N" in r.stderr
    r = kf(kf_binary, "run", "openni2://", "--frames", 10, "--out", tmp_path / "o")
    assert r.returncode == 1, (r.returncode, r.stderr)  # an error, not a signal
    assert ("no OpenNI2 camera could be opened" in r.stderr
            or "built without OpenNI2" in r.stderr), r.stderr
    r = kf(kf_binary, "stream", "openni2://", "--frames", 10, "--to", "127.0.0.1:9")
    assert r.returncode == 1 and "openni2://" in r.stderr, r.stderr


def test_serve_feeds_itself_from_a_source_and_records_it(kf_binary, tmp_path):
    rec = tmp_path / "rec"
    serve = ServeProcess(kf_binary, tmp_path / "served", "--no-mesh", "--source",
                         "synthetic:frames=30,noise=none", "--record", str(rec))
    try:
        deadline = time.time() + 60
        while "frames fed" not in serve.log_text() and time.time() < deadline:
            time.sleep(0.2)
        assert "30 frames fed (0 load errors), 30 recorded" in serve.log_text(), serve.log_text()
        assert serve.stop() == 0
    finally:
        serve.kill()
    report = json.loads((tmp_path / "served" / "report.json").read_text())
    processed = report["server"]["frames_processed"]
    assert processed + report["server"]["frames_dropped_queue_full"] == 30
    assert len(np.loadtxt(tmp_path / "served" / "trajectory.txt", ndmin=2)) == processed
    assert len(list((rec / "depth").glob("*.png"))) == 30
    assert report["map_file"]["frames"] == processed

    r = kf(kf_binary, "serve", "--port", 0, "--tablet-port", -1, "--http-port", -1, "--out",
           tmp_path / "none", "--source", "openni2://")
    assert r.returncode == 1 and "openni2://" in r.stderr, r.stderr
    assert not (tmp_path / "none" / "report.json").exists()
