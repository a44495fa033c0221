"""Soak: a producer at 30 Hz and 8 browser viewers, 2 of which never read, against one
`knobfusion serve` for KF_SOAK_SECONDS (60 in CI; the issue's 10 minutes by hand with
KF_SOAK_SECONDS=600), then SIGTERM in the middle of the stream. Checks that every frame the
server received was answered or counted as dropped, that the producer and the reading viewers
were never stalled, that the server's resident memory stays bounded after warm-up, and that
the trajectory, mesh and map hold every frame that was fused."""
import json
import os
import signal
import socket
import subprocess
import threading
import time
import urllib.request

import numpy as np

from server_util import ServeProcess, load_trajectory, read_latency_csv

SOAK_S = float(os.environ.get("KF_SOAK_SECONDS", "60"))
RATE_HZ = 30
VIEWERS, STALLED_VIEWERS = 8, 2
# Resident memory may grow this much from the end of warm-up (a quarter of the run, at least
# 15 s) to the end: the trajectory and the frame log keep every frame (< 1 KiB each), nothing
# else may grow with time.
GROWTH_BOUND_MIB = 8 + SOAK_S * RATE_HZ / 1024


def rss_kib(pid):
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    raise RuntimeError("no VmRSS")


class Viewer(threading.Thread):
    """One /events stream over a raw socket; `reads` False: connect, ask, never read."""

    def __init__(self, port, reads):
        super().__init__(daemon=True)
        self.sock = socket.create_connection(("127.0.0.1", port), timeout=30)
        if not reads:  # a small window, so that the server's writes block soon
            self.sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
        self.sock.sendall(b"GET /events HTTP/1.1\r\nHost: soak\r\n\r\n")
        self.reads, self.events, self.last_event = reads, 0, None
        self.stop = threading.Event()

    def run(self):
        if not self.reads:
            self.stop.wait()
            return
        tail = b""
        while not self.stop.is_set():
            try:
                chunk = self.sock.recv(1 << 16)
            except OSError:
                return
            if not chunk:
                return
            window = tail + chunk
            found = window.count(b"event: frame\n")
            if found:
                self.events += found
                self.last_event = time.time()
            tail = window[-16:]

    def close(self):
        self.stop.set()
        self.sock.close()


def test_soak_producer_viewers_and_sigterm(kf_binary, tmp_path):
    served = tmp_path / "served"
    serve = ServeProcess(kf_binary, served)
    frames = int((SOAK_S + 30) * RATE_HZ)  # still streaming when SIGTERM comes
    csv = tmp_path / "latency.csv"
    viewers = []
    try:
        viewers = [Viewer(serve.ports["http"], reads=i >= STALLED_VIEWERS) for i in range(VIEWERS)]
        for v in viewers:
            v.start()
        producer = subprocess.Popen(
            [str(kf_binary), "stream", f"synthetic:frames={frames},noise=none", "--to",
             f"127.0.0.1:{serve.ports['kf']}", "--rate", "real", "--latency-csv", str(csv),
             "-q"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        start = time.time()
        samples = []  # (seconds since start, RSS KiB)
        while time.time() - start < SOAK_S:
            samples.append((time.time() - start, rss_kib(serve.proc.pid)))
            assert producer.poll() is None, producer.communicate()
            time.sleep(0.5)
        with urllib.request.urlopen(
                f"http://127.0.0.1:{serve.ports['http']}/state.json", timeout=10) as r:
            state = json.load(r)
        sigterm_at = time.time()
        assert serve.stop(signal.SIGTERM, timeout=120) == 0, serve.log_text()
        out, err = producer.communicate(timeout=60)
    finally:
        for v in viewers:
            v.close()
        serve.kill()
    assert "server stopping" in err, "the producer was cut off by the shutdown: " + out + err

    report = json.loads((served / "report.json").read_text())
    server = report["server"]
    received = server["frames_received"]
    # The producer was never held up: about 30 frames a second reached the server.
    assert received >= 0.9 * RATE_HZ * SOAK_S, server
    # Every frame received was processed or dropped from the full queue ...
    assert server["frames_processed"] + server["frames_dropped_queue_full"] == received, server
    # ... and answered, or counted as a result the producer did not read in time.
    lat = read_latency_csv(csv)
    answered = int(lat["status"].isin(["fused", "tracking_failed", "skipped", "dropped"]).sum())
    assert answered + server["results_dropped_unread"] == received, (answered, server)
    assert server["clients_dropped"] == 0, server["recent_drop_reasons"]

    # The viewers that read kept receiving frames to the end; the stalled ones were cut off.
    for v in viewers[STALLED_VIEWERS:]:
        assert v.events >= 0.25 * server["frames_processed"], (v.events, server)
        assert sigterm_at - v.last_event < 5, "a reading viewer stalled"
    if SOAK_S >= 30:  # a stalled viewer is dropped after 10 s without progress
        assert state["server"]["viewers"]["viewers"] == VIEWERS - STALLED_VIEWERS, state["server"]

    # Resident memory after warm-up.
    t = np.array([s[0] for s in samples])
    rss = np.array([s[1] for s in samples]) / 1024
    warm = rss[t >= max(15, SOAK_S / 4)]
    growth = warm.max() - warm[0]
    print(f"soak {SOAK_S:.0f} s: {received} frames received, RSS {warm[0]:.0f} -> "
          f"{warm[-1]:.0f} MiB (max {warm.max():.0f}), growth {growth:.1f} MiB")
    assert growth < GROWTH_BOUND_MIB, (growth, list(zip(t, rss)))

    # Nothing fused was lost: the trajectory, the map and the mesh hold every processed frame.
    trajectory = load_trajectory(served / "trajectory.txt")
    assert len(trajectory) == server["frames_processed"], (len(trajectory), server)
    assert report["map_file"]["frames"] == server["frames_processed"], report["map_file"]
    assert (served / "map.kfmap").stat().st_size == report["map_file"]["bytes"]
    with open(served / "mesh.ply", "rb") as f:
        header = f.read(400).decode("ascii", "replace")
    vertices = int(header.split("element vertex ")[1].split()[0])
    assert vertices > 1000
