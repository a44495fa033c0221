"""The Python datasets take a camera as the CLI does: camera="fx,fy,cx,cy[,depth_scale]" over
a folder's camera.json over its format's own, and say where it came from."""
import json
import shutil

import pytest

import knobfusion as kf


def test_camera_argument_and_camera_json(fr1, tmp_path):
    assert kf.open_dataset(fr1).intrinsics_source == "preset ros-default"
    d = kf.open_dataset(fr1, camera="500,501,320,240")
    assert d.intrinsics_source == "--camera 500,501,320,240"
    assert (d.intrinsics.fx, d.intrinsics.fy) == (250, 250.5)
    with pytest.raises(ValueError, match="--camera 1,2,3: 3 values"):
        kf.open_dataset(fr1, camera="1,2,3")

    folder = tmp_path / "few"
    (folder / "depth").mkdir(parents=True)
    lines = [l for l in (fr1 / "depth.txt").read_text().splitlines() if not l.startswith("#")]
    for line in lines[:3]:
        shutil.copy(fr1 / line.split()[1], folder / line.split()[1])
    (folder / "depth.txt").write_text("\n".join(lines[:3]) + "\n")
    (folder / "camera.json").write_text(json.dumps({"fx": 600, "fy": 600, "cx": 320, "cy": 240}))
    d = kf.open_dataset(folder)
    assert d.intrinsics_source == str(folder / "camera.json")
    assert d.intrinsics.fx == 300
    assert len(d) == 3 and d[0].depth.shape == (240, 320)
