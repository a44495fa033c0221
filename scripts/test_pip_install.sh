#!/usr/bin/env bash
# `pip install .` as a user runs it, reusing the CMake build tree (scikit-build-core configures
# build/ with its usual options and builds only the module's target, so nothing is compiled
# twice), installed into build/pip-target; then the README's quick start on a synthetic
# sequence imports the package from there alone (not from the sources).
set -euo pipefail
cd "$(dirname "$0")/.."
python="$PWD/build/venv/bin/python"
target="$PWD/build/pip-target"
rm -rf "$target"
CMAKE_GENERATOR="Unix Makefiles" "$python" -m pip install -q --no-build-isolation --no-deps \
  --target "$target" -Cbuild-dir=build -Ccmake.define.KF_BUILD_TESTS=ON \
  -Ccmake.define.KF_BUILD_BENCH=ON .
cd /tmp
PYTHONPATH="$target" "$python" - "$target" <<'PY'
import pathlib
import sys

import knobfusion as kf

installed = pathlib.Path(sys.argv[1])
assert pathlib.Path(kf.__file__).parent == installed / "knobfusion", kf.__file__
data = kf.open_dataset("synthetic:frames=20")
slam = kf.Pipeline(kf.Config(), data.intrinsics)
results = [slam.process(f.depth, timestamp=f.timestamp) for f in data]
assert all(r.fused for r in results), [r.status for r in results]
rmse = kf.eval.ate(slam.trajectory, data.ground_truth)["translation"]["rmse_m"]
assert rmse < 0.01, rmse
import knobfusion.analysis.lasso, knobfusion.dse.space  # noqa: E401,F401
print(f"pip install .: knobfusion from {installed}, 20 synthetic frames, ATE {rmse * 1000:.2f} mm")
PY
