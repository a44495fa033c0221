"""The compiled module, with a message that says how to get it when it is missing."""
try:
    from . import _core as core  # noqa: F401
except ImportError as e:  # pragma: no cover - the message is what matters
    raise ImportError(
        "knobfusion's C++ module (knobfusion._core) is not available: install the package with "
        "`pip install .` from the repository, or build with -DKF_WITH_PYTHON_MODULE=ON and put "
        f"build/python on PYTHONPATH ({e})") from None
