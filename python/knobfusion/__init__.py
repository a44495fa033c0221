"""knobfusion: real-time dense RGB-D SLAM (voxel-hashing TSDF, ray casting, ICP) whose kernels
are parameterised by knobs, with its design-space exploration and analysis.

    import knobfusion as kf
    data = kf.open_dataset("../shared/data/tum_fr1_xyz")
    slam = kf.Pipeline(kf.Config(), data.intrinsics)
    for frame in data:
        result = slam.process(frame.depth, timestamp=frame.timestamp)
    slam.save_mesh("mesh.ply")

The SLAM core (Config, Pipeline, open_dataset, eval, knobs) needs the compiled module
knobfusion._core (`pip install .`, or a build with KF_WITH_PYTHON_MODULE=ON and build/python on
PYTHONPATH); the analysis (knobfusion.analysis) and the DSE driver (knobfusion.dse) do not.
"""
from pkgutil import extend_path

# The compiled module may live in another folder of sys.path than this file (a build tree).
__path__ = extend_path(__path__, __name__)

__version__ = "0.1.0"

_CORE_NAMES = {
    "Config": "config", "Intrinsics": "config", "Pipeline": "pipeline",
    "FrameResult": "pipeline", "Trajectory": "pipeline", "Mesh": "pipeline",
    "open_dataset": "datasets", "Dataset": "datasets", "Frame": "datasets",
}
__all__ = sorted(_CORE_NAMES) + ["eval", "knobs", "analysis", "dse"]


def __getattr__(name):
    """The core names import the compiled module on first use, so `import knobfusion` and its
    pure-Python subpackages work without it."""
    import importlib
    if name in _CORE_NAMES:
        return getattr(importlib.import_module(f".{_CORE_NAMES[name]}", __name__), name)
    if name in ("eval", "knobs", "analysis", "dse"):
        return importlib.import_module(f".{name}", __name__)
    raise AttributeError(f"module 'knobfusion' has no attribute '{name}'")
