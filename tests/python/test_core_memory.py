"""2,000 frames through one pipeline: resident memory stays bounded by the map's own growth."""
import numpy as np

import knobfusion as kf


def resident_mib() -> float:
    with open("/proc/self/statm") as f:
        pages = int(f.read().split()[1])
    import os
    return pages * os.sysconf("SC_PAGE_SIZE") / 2**20


def test_2000_frames_keep_resident_memory_bounded():
    data = kf.open_dataset("synthetic:trajectory=orbit,frames=100")
    frames = [data[i] for i in range(len(data))]
    ping_pong = frames + frames[::-1]  # continuous motion, the same space over and over
    slam = kf.Pipeline(None, data.intrinsics)
    rss = {}
    for i in range(2000):
        f = ping_pong[i % len(ping_pong)]
        r = slam.process(f.depth, timestamp=i / 30.0)
        assert r.fused, (i, r.status, r.skipped_reason)
        if i in (399, 1999):  # after the map has seen everything twice; the end
            rss[i] = resident_mib()
    growth = rss[1999] - rss[399]
    # What legitimately grows: the trajectory and per-frame logs (< 1 KiB a frame, ~1.5 MiB).
    assert growth < 8, f"resident memory grew {growth:.1f} MiB over 1,600 frames"
    assert len(slam.trajectory) == 2000
    assert np.isfinite(slam.trajectory.poses).all()
