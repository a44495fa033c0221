"""`knobfusion serve` keeps its map: written on SIGINT/SIGTERM and on a SAVE request, started
from a saved map with --load-map (refused at start when the file is bad), and a session resumed
from a map follows the uninterrupted run."""
import json
import signal
import subprocess

import numpy as np

from server_util import ServeProcess, load_trajectory


def run(cmd, timeout=300):
    return subprocess.run([str(c) for c in cmd], capture_output=True, text=True, timeout=timeout)


def stream(kf_binary, serve, source, *args):
    return run([kf_binary, "stream", source, "--to", f"127.0.0.1:{serve.ports['kf']}", "--rate",
                "max", "-q", *args])


def test_save_request_and_shutdown_write_the_map(kf_binary, tmp_path):
    served = tmp_path / "served"
    serve = ServeProcess(kf_binary, served, "--no-mesh")
    try:
        r = stream(kf_binary, serve, "synthetic:frames=20,noise=none", "--save-map")
        assert r.returncode == 0, r.stderr + serve.log_text()
        assert f"the server saved its map to {served}/map.kfmap" in r.stdout, r.stdout
        assert "20 frames)" in r.stdout
        on_request = (served / "map.kfmap").read_bytes()
        r = stream(kf_binary, serve, "synthetic:frames=30,noise=none", "--first", "20")
        assert r.returncode == 0, r.stderr + serve.log_text()
        assert serve.stop(signal.SIGTERM) == 0, serve.log_text()
    finally:
        serve.kill()
    report = json.loads((served / "report.json").read_text())
    assert report["map_file"]["frames"] == 30, report["map_file"]
    assert report["map_file"]["bytes"] == (served / "map.kfmap").stat().st_size
    assert (served / "map.kfmap").read_bytes() != on_request, "SIGTERM wrote the map again"
    # The file is a map `run` goes on from.
    r = run([kf_binary, "run", "synthetic:frames=3,noise=none", "--out", tmp_path / "after",
             "--load-map", served / "map.kfmap", "-q", "--no-mesh", "--previews", 0])
    assert r.returncode == 0, r.stderr


def test_a_session_resumed_from_a_map_follows_the_uninterrupted_run(kf_binary, fr1, tmp_path):
    whole = run([kf_binary, "run", fr1, "--frames", 120, "--out", tmp_path / "whole", "-q",
                 "--no-mesh", "--previews", 0])
    assert whole.returncode == 0, whole.stderr
    first = run([kf_binary, "run", fr1, "--frames", 60, "--out", tmp_path / "first", "-q",
                 "--no-mesh", "--previews", 0, "--save-map", tmp_path / "at60.kfmap"])
    assert first.returncode == 0, first.stderr
    serve = ServeProcess(kf_binary, tmp_path / "served", "--no-mesh", "--load-map",
                         str(tmp_path / "at60.kfmap"))
    try:
        r = stream(kf_binary, serve, fr1, "--first", 60, "--frames", 60)
        assert r.returncode == 0, r.stderr + serve.log_text()
        assert serve.stop() == 0, serve.log_text()
    finally:
        serve.kill()
    assert "at60.kfmap loaded" in serve.log_path.read_text()
    uninterrupted = load_trajectory(tmp_path / "whole" / "trajectory.txt")
    resumed = load_trajectory(tmp_path / "served" / "trajectory.txt")
    assert len(resumed) == 60
    np.testing.assert_allclose(resumed[:, 0], uninterrupted[60:, 0], rtol=0, atol=1e-6)
    assert np.abs(resumed[:, 1:4] - uninterrupted[60:, 1:4]).max() < 1e-4  # the bound


def test_bad_maps_are_refused_before_the_server_starts(kf_binary, tmp_path):
    saved = run([kf_binary, "run", "synthetic:frames=3", "--out", tmp_path / "s", "-q",
                 "--no-mesh", "--previews", 0, "--save-map", tmp_path / "s.kfmap"])
    assert saved.returncode == 0, saved.stderr
    truncated = tmp_path / "truncated.kfmap"
    truncated.write_bytes((tmp_path / "s.kfmap").read_bytes()[:5000])
    cases = [
        (["--load-map", truncated], "truncated.kfmap: truncated: 5000 bytes"),
        (["--load-map", tmp_path / "s.kfmap", "--voxel-size", 0.02],
         "map.voxel_size_m = 0.01, this run has 0.02"),
        (["--initial-pose", 0, 0, 0, 0, 0, 0, 1], "--initial-pose is the pose to go on from"),
        (["--no-save-map", "--save-map", tmp_path / "x.kfmap"], "contradict"),
    ]
    for extra, message in cases:
        ports = tmp_path / "ports.json"
        r = run([kf_binary, "serve", "--port", 0, "--tablet-port", -1, "--http-port", -1,
                 "--ports-file", ports, "--out", tmp_path / "out", *extra], timeout=30)
        assert r.returncode != 0 and message in r.stderr, (extra, r.stderr)
        assert not ports.exists(), "no port was bound"


def test_a_save_request_without_a_map_file_is_answered_not_fatal(kf_binary, tmp_path):
    serve = ServeProcess(kf_binary, tmp_path / "served", "--no-mesh", "--no-save-map")
    try:
        r = stream(kf_binary, serve, "synthetic:frames=5,noise=none", "--save-map")
        assert r.returncode != 0
        assert "the server did not save its map: the server was started without a map file" in \
            r.stderr, r.stderr
        again = stream(kf_binary, serve, "synthetic:frames=10,noise=none", "--first", "5")
        assert again.returncode == 0, again.stderr + serve.log_text()
        assert serve.stop() == 0, serve.log_text()
    finally:
        serve.kill()
    assert not (tmp_path / "served" / "map.kfmap").exists()
    assert "map_file" not in json.loads((tmp_path / "served" / "report.json").read_text())
