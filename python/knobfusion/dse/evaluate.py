"""Measuring one design: a whole `knobfusion run` of the benchmark with the kernel under test
on OpenCL (the other stages on the CPU backend), read back from its report.json into one
results_schema row. A design that breaks a rule, does not build or does not run becomes a row
with status invalid / build_failed / run_failed and the binary's message, never an exception.

Columns filled (see results_schema): the paper's stage columns from the stages' mean ms per
frame (Tracking1 = track, Fusion_allocate = allocate, Fusion_integrate = fuse, or the
Combined kernel's stage, Fusion = their sum, Raycast = raycast, Total_time = frame), the
stages' medians, the kernel under test's device time per frame it ran in (kernel_ms: the
mean launch times the launches per frame; kernel_ms_median: the median launch, for kernels
launched once a frame; ICP, launched per pyramid level and iteration, has only the mean;
frames whose tracking failed skip fusion, so the map kernels can run in fewer frames than the
benchmark has), its OpenCL resource figures and build time, ATE, end-to-end speed.
"""
from __future__ import annotations

import ctypes
import json
import os
import signal
import subprocess
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

from ..analysis import results_schema as rs
from .space import DesignSpace

# Per kernel: the OpenCL kernel under test (report.json "kernels") and the backend flags.
KERNEL_UNDER_TEST = {"depth_fusion": "fuse", "raycasting": "raycast", "combined": "combined",
                     "icp": "icp_terms", "baseline": None}
KERNEL_STAGE = {"depth_fusion": "fuse", "raycasting": "raycast", "combined": "combined",
                "icp": "track", "baseline": "frame"}
_MAP_OPENCL = ["--map-backend", "opencl", "--icp-backend", "cpu"]
BACKEND_ARGS = {
    "depth_fusion": lambda k: _MAP_OPENCL + ["--knobs-fusion", k],
    "raycasting": lambda k: _MAP_OPENCL + ["--knobs-raycast", k],
    "combined": lambda k: _MAP_OPENCL + ["--combined", "--knobs-combined", k],
    "icp": lambda k: ["--map-backend", "cpu", "--icp-backend", "opencl", "--knobs-icp", k],
    "baseline": lambda k: ["--map-backend", "cpu", "--icp-backend", "cpu"],
}
# `knobfusion run` flags for the knobs that choose the algorithm, not only how it runs: the
# binary takes those from its settings and refuses a knob set that contradicts them.
_ALGORITHM_FLAGS = {
    "interpolate": lambda v: [] if v else ["--no-interpolate"],
    "refine": lambda v: [] if v else ["--no-refine"],
    "minmax": lambda v: ["--minmax", str(v)],
    "point_interpolation": lambda v: [] if v else ["--icp-nearest-points"],
    "normal_interpolation": lambda v: [] if v else ["--icp-nearest-normals"],
}
_ALGORITHM_KERNELS = ("raycasting", "icp")


def algorithm_args(space: DesignSpace, design) -> list[str]:
    """The settings flags that agree with the design's algorithm knobs."""
    if space.kernel not in _ALGORITHM_KERNELS:
        return []
    args: list[str] = []
    for k, v in zip(space.knobs, design):
        if k.binary and k.name in _ALGORITHM_FLAGS:
            args += _ALGORITHM_FLAGS[k.name](v)
    return args


_CL_FIELDS = {"cl_local_mem_bytes": "local_mem_bytes", "cl_private_mem_bytes": "private_mem_bytes",
              "cl_binary_bytes": "binary_bytes", "cl_build_ms": "build_ms",
              "cl_preferred_wg_multiple": "preferred_work_group_multiple",
              "cl_max_wg_size": "max_work_group_size"}
ERROR_CHARS = 2000  # of the binary's stderr kept in the row
_PR_SET_PDEATHSIG = 1


def _die_with_parent() -> None:
    """Run in the child: a killed driver takes its benchmark run with it (Linux prctl)."""
    try:
        ctypes.CDLL(None, use_errno=True).prctl(_PR_SET_PDEATHSIG, signal.SIGKILL)
    except (OSError, AttributeError):
        pass


def classify_failure(message: str) -> str:
    """The status of a run that exited non-zero, from the binary's message."""
    if "invalid knob set" in message or "cannot run on this device" in message:
        return rs.STATUS_INVALID
    if "OpenCL: building" in message or "clBuildProgram" in message:
        return rs.STATUS_BUILD_FAILED
    return rs.STATUS_RUN_FAILED


def _stage(report, name, field_name):
    return report.get("stages", {}).get(name, {}).get(field_name)


def row_from_report(kernel: str, report: dict) -> dict:
    """The measured columns of one run's report.json (status ok)."""
    mean = {s: _stage(report, s, "mean_ms") for s in rs.DSE_STAGES}
    integrate = mean["combined"] if kernel == "combined" else mean["fuse"]
    frames = report.get("speed", {}).get("frames") or report.get("frames", {}).get("attempted")
    row = {
        "Tracking1": mean["track"], "Raycast": mean["raycast"],
        "Fusion_allocate": mean["allocate"], "Fusion_integrate": integrate,
        "Fusion": None if integrate is None else integrate + (mean["allocate"] or 0.0),
        "Total_time": mean["frame"], "frames": frames,
        "ate": report.get("accuracy", {}).get("ate", {}).get("translation", {}).get("rmse_m"),
        "fps_end_to_end": report.get("speed", {}).get("fps_end_to_end"),
        "wall_s": report.get("speed", {}).get("wall_s"),
        "tracking_failures": report.get("frames", {}).get("tracking_failures"),
        "status": rs.STATUS_OK, "fit": "Y",
    }
    for s in rs.DSE_STAGES:
        row[f"stage_{s}_ms_median"] = _stage(report, s, "median_ms")
    name = KERNEL_UNDER_TEST[kernel]
    if name is None:  # the CPU baseline: the whole frame is "the kernel"
        row["kernel_ms"], row["kernel_ms_median"] = mean["frame"], row["stage_frame_ms_median"]
        return row
    k = report.get("kernels", {}).get(name)
    if not k or not k.get("launches") or not frames:
        row.update(status=rs.STATUS_RUN_FAILED,
                   error=f"report.json has no launches of kernel '{name}'")
        return row
    # Launches per frame the kernel ran in (its stage's count; frames whose tracking failed
    # skip fusion): 1 for the map kernels, one per ICP iteration for icp_terms.
    ran = _stage(report, KERNEL_STAGE[kernel], "count") or frames
    per_frame = max(1.0, k["launches"] / ran)
    # With several launches a frame (ICP: pyramid levels x iterations, of very different
    # sizes) the median launch says nothing about a frame's total: no per-frame median then.
    row.update(kernel_ms=k["total_ms"] / k["launches"] * per_frame, kernel_launches=k["launches"],
               kernel_launch_ms_median=k["median_ms"],
               kernel_ms_median=k["median_ms"] if per_frame == 1.0 else None)
    for column, key in _CL_FIELDS.items():
        row[column] = k.get(key)
    return row


@dataclass
class Benchmark:
    input: str  # a dataset folder or synthetic spec, as `knobfusion run` takes it
    frames: int = 100
    name: str = ""  # results' benchmark column (default: "<input folder>_<frames>")
    extra_args: list[str] = field(default_factory=list)  # more `knobfusion run` flags

    @property
    def label(self) -> str:
        if self.name:
            return self.name
        stem = self.input.rstrip("/").split("/")[-1].split(":")[0] or "input"
        return f"{stem}_{self.frames}"


@dataclass
class BinaryEvaluator:
    binary: str
    benchmark: Benchmark
    device: str | None = None  # --device of knobfusion run
    timeout_s: float = 900.0
    warm_cache: bool = False  # keep PoCL's kernel cache (build times then are not honest)
    heartbeat_s: float = 30.0

    def command(self, space: DesignSpace, design, out_dir: str) -> list[str]:
        cmd = [self.binary, "run", self.benchmark.input, "--frames", str(self.benchmark.frames),
               "--out", out_dir, "--quiet", "--no-mesh", "--previews", "0"]
        cmd += BACKEND_ARGS[space.kernel](space.binary_knobs(design))
        cmd += algorithm_args(space, design)
        if self.device and space.kernel != "baseline":
            cmd += ["--device", self.device]
        return cmd + list(space.run_args) + list(self.benchmark.extra_args)

    def evaluate(self, space: DesignSpace, design, heartbeat=lambda: None) -> dict:
        broken = space.broken_rule(design)
        if broken is not None:
            return {"status": rs.STATUS_INVALID, "error": f"breaks {broken.id}: {broken.text}"}
        env = dict(os.environ)
        if not self.warm_cache:
            env["POCL_KERNEL_CACHE"] = "0"
        with tempfile.TemporaryDirectory(prefix="kf-dse-") as out:
            cmd = self.command(space, design, out)
            started = time.monotonic()
            with open(Path(out) / "stderr.txt", "w+") as err:
                proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=err, env=env,
                                        preexec_fn=_die_with_parent)
                try:
                    status = self._wait(proc, started, heartbeat)
                except BaseException:  # Ctrl-C or SIGTERM of the driver: stop the run too
                    proc.kill()
                    proc.wait()
                    raise
                err.seek(0)
                message = err.read()[-ERROR_CHARS:].strip()
            elapsed = time.monotonic() - started
            base = {"eval_s": elapsed, "pocl_cache": "warm" if self.warm_cache else "cold"}
            if status == "timeout":
                return base | {"status": rs.STATUS_RUN_FAILED, "error":
                               f"timed out after {self.timeout_s:g} s; {message}".strip()}
            if proc.returncode != 0:
                failure = classify_failure(message)
                return base | {"status": failure, "error": message or f"exit {proc.returncode}",
                               "fit": "N" if failure == rs.STATUS_BUILD_FAILED else None}
            try:
                report = json.loads((Path(out) / "report.json").read_text())
            except (OSError, json.JSONDecodeError) as e:
                return base | {"status": rs.STATUS_RUN_FAILED, "error": f"no report.json: {e}"}
        return base | row_from_report(space.kernel, report)

    def _wait(self, proc, started, heartbeat) -> str:
        last_beat = started
        while True:
            # Waits at most 1 s at a time (for the heartbeat), and never past the timeout: a
            # timeout under 1 s must hold too.
            remaining = self.timeout_s - (time.monotonic() - started)
            if remaining <= 0:
                proc.kill()
                proc.wait()
                return "timeout"
            try:
                proc.wait(timeout=min(1.0, remaining))
                return "exited"
            except subprocess.TimeoutExpired:
                now = time.monotonic()
                if now - last_beat > self.heartbeat_s:
                    heartbeat()
                    last_beat = now
