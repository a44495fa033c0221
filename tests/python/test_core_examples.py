"""examples/*.py run as a user runs them (short inputs) and do what they say."""
import os
import subprocess
import sys

from conftest import REPO


def run_example(name, *args, cwd):
    path = os.pathsep.join(os.path.abspath(p)
                           for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p)
    r = subprocess.run([sys.executable, str(REPO / "examples" / name), *map(str, args)],
                       capture_output=True, text=True, timeout=900, cwd=cwd,
                       env={**os.environ, "PYTHONPATH": path})
    assert r.returncode == 0, r.stderr
    return r.stdout


def test_fuse_a_tum_folder_and_save_a_mesh(shared_data, tmp_path):
    out = run_example("fuse_tum_folder.py", shared_data / "tum_fr1_xyz", "--frames", 20,
                      "--out", tmp_path / "m.ply", cwd=tmp_path)
    assert (tmp_path / "m.ply").stat().st_size > 100_000
    assert out.startswith("20 frames, ") and "ATE RMSE" in out


def test_track_a_synthetic_sequence_and_plot_it(tmp_path):
    out = run_example("track_synthetic.py", "--frames", 20, "--out", tmp_path / "t.png",
                      cwd=tmp_path)
    assert (tmp_path / "t.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert float(out.split("ATE RMSE ")[1].split(" mm")[0]) < 5


def test_knob_sweep_on_pocl_with_a_pareto_plot(tmp_path):
    out = run_example("knob_sweep.py", "--frames", 6, "--out", tmp_path / "p.png", cwd=tmp_path)
    assert (tmp_path / "p.png").exists()
    assert out.count(" ms, ATE ") == 6 and "designs on the Pareto front" in out
