"""Loopback end to end: `knobfusion stream` replays 100 frames of fr1/xyz to `knobfusion serve`
in each protocol; every frame comes back with an image, and the server's trajectory equals an
offline `knobfusion run` on the same frames. SIGINT writes the outputs."""
import signal
import subprocess

import numpy as np

from server_util import ServeProcess, free_udp_port, load_trajectory, read_latency_csv

FRAMES = 100
IMAGE_320x240 = 320 * 240 * 4
IMAGE_TABLET = 320 * 180 * 4


def run(cmd, **kw):
    return subprocess.run([str(c) for c in cmd], capture_output=True, text=True, timeout=300, **kw)


def assert_same_trajectory(served, offline):
    a, b = load_trajectory(served), load_trajectory(offline)
    assert a.shape == b.shape, (a.shape, b.shape)
    np.testing.assert_allclose(a[:, 0], b[:, 0], rtol=0, atol=1e-6)  # timestamps
    np.testing.assert_allclose(a[:, 1:4], b[:, 1:4], rtol=0, atol=1e-5)  # metres
    np.testing.assert_allclose(np.abs(np.sum(a[:, 4:] * b[:, 4:], axis=1)), 1, atol=1e-6)  # |q.q'|


def test_kf_protocol_matches_offline_run(kf_binary, fr1, tmp_path):
    serve = ServeProcess(kf_binary, tmp_path / "served", "--no-mesh")
    try:
        csv = tmp_path / "latency.csv"
        r = run([kf_binary, "stream", fr1, "--to", f"127.0.0.1:{serve.ports['kf']}", "--rate", "max",
                 "--frames", FRAMES, "--compress", "--latency-csv", csv, "-q"])
        assert r.returncode == 0, r.stderr + serve.log_text()
        assert serve.stop() == 0, serve.log_text()
    finally:
        serve.kill()
    lat = read_latency_csv(csv)
    assert len(lat) == FRAMES
    assert (lat["image_bytes"] == IMAGE_320x240).all(), "every frame returns a rendered view"
    assert (lat["status"] == "fused").all()
    assert lat["latency_ms"].notna().all()

    offline = tmp_path / "offline"
    r = run([kf_binary, "run", fr1, "--frames", FRAMES, "--out", offline, "-q", "--no-mesh",
             "--previews", 0])
    assert r.returncode == 0, r.stderr
    assert_same_trajectory(tmp_path / "served" / "trajectory.txt", offline / "trajectory.txt")
    assert (tmp_path / "served" / "report.json").exists()
    assert (tmp_path / "served" / "render.png").exists()


def test_tablet_protocol_matches_offline_run(kf_binary, fr1, tmp_path):
    udp = free_udp_port()
    serve = ServeProcess(kf_binary, tmp_path / "served", "--tablet-image-port", str(udp))
    depth_folder = tmp_path / "tablet_view"
    try:
        csv = tmp_path / "latency.csv"
        r = run([kf_binary, "stream", fr1, "--to", f"127.0.0.1:{serve.ports['tablet']}",
                 "--protocol", "tablet", "--udp-port", udp, "--rate", "max", "--frames", FRAMES,
                 "--depth-folder", depth_folder, "--latency-csv", csv, "-q"])
        assert r.returncode == 0, r.stderr + serve.log_text()
        assert serve.stop(signal.SIGTERM) == 0, serve.log_text()
    finally:
        serve.kill()
    lat = read_latency_csv(csv)
    assert len(lat) == FRAMES
    assert (lat["image_bytes"] == IMAGE_TABLET).all(), "every frame's image arrives over UDP"
    served = tmp_path / "served"
    assert (served / "mesh.ply").exists(), "SIGTERM writes the mesh"

    # Offline on the same 320x180 millimetre depth maps the server projected the points into.
    offline = tmp_path / "offline"
    r = run([kf_binary, "run", depth_folder, "--full-resolution", "--out", offline, "-q",
             "--no-mesh", "--previews", 0])
    assert r.returncode == 0, r.stderr
    assert_same_trajectory(served / "trajectory.txt", offline / "trajectory.txt")

