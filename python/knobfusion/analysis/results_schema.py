"""The columns of one design-space result row: the single source of truth for their names,
types and units. Writers (the DSE driver) and readers (results_io, the analysis) import the
names from here, never spell them themselves.

One row is one design (one knob combination of one kernel), built for one device and run on
one benchmark. The layout follows the CSVs published with the reference paper (Gautier,
Althoff, Kastner, "FPGA Architectures for Real-time Dense SLAM"; ../shared/data/seed_dse), so
that one analysis reads their rows and ours:

identity   ID_x (design name), kernel (KERNELS key), device, benchmark, timestamp (ISO 8601,
           UTC; empty for the paper's rows)
knobs      knob_<name>: one REAL column per knob, the knob's value or its category's code
           (categories are coded 0, 1, 2... in the order of docs/knobs.md, e.g. XyzLoop
           0 = loop, 1 = work-items). The set depends on the kernel; PAPER_KNOBS lists the
           paper's and KNOB_DISPLAY_NAMES their names in its Tables I/III. New knobs only need
           the knob_ prefix.
resources  the paper's FPGA figures (estim_* compiler estimates in % of the device, logic in
           ALMs, mem in bits, ram in M10K blocks, dsp, fmax in MHz, fit Y/N) and ours for
           OpenCL devices (cl_*: kernel local/private memory, binary size, build time,
           preferred work-group multiple, maximum work-group size)
times      mean milliseconds per frame of each pipeline stage, named as in the paper
           (Tracking1 ... Total_time), plus kernel_ms*: the device time of the kernel under
           test alone (OpenCL profiling events), which is what our DSE optimises
quality    ate: TUM absolute trajectory error (RMSE, metres) over the benchmark's frames
outcome    status (STATUSES), error (free text; why it failed)
dse run    ours only (knobfusion dse): the study, space file, canonical knob set and worker of
           the row, per-stage wall-clock medians over frames (stage_*_ms_median), the kernel's
           launches and median per launch, end-to-end speed and the evaluation's own time

Storage: CSV with these headers (plus the knob columns; absent optional columns read as
empty), or an SQLite table named SQLITE_TABLE with the same column names and the SQL types of
`Column.sql_type`. Write with results_io.write_results_csv / write_results_sqlite, which check
every row against this schema; read with results_io.load_results. Empty `fit` means "not
applicable" and counts as Y.
"""
from __future__ import annotations

from dataclasses import dataclass

SQLITE_TABLE = "results"

# status values. A row enters the analysis only when it is "ok" (and fit == "Y").
STATUS_OK = "ok"
STATUS_BUILD_FAILED = "build_failed"  # did not compile, or (FPGA) did not fit the device
STATUS_RUN_FAILED = "run_failed"  # built, but crashed, timed out or produced no timing
STATUS_INVALID = "invalid"  # ran, but its output failed verification against the reference,
# or its knob combination breaks a constraint of docs/knobs.md
STATUSES = (STATUS_OK, STATUS_BUILD_FAILED, STATUS_RUN_FAILED, STATUS_INVALID)

KNOB_PREFIX = "knob_"

# Kernel identifiers (the paper's file names) and their display names.
KERNELS = {
    "depth_fusion": "Depth Fusion",
    "raycasting": "Ray Casting",
    "icp": "ICP",
    "combined": "Combined",
    "baseline": "Baseline CPU",
    # The paper's multi-kernel DE5 designs: several kernels in one FPGA image, one design a row.
    "combined_icp": "Combined + ICP",
    "depth_fusion_raycasting_icp": "Depth Fusion + Ray Casting + ICP",
}


@dataclass(frozen=True)
class Column:
    name: str
    sql_type: str  # TEXT, INTEGER or REAL
    unit: str
    doc: str

    @property
    def pandas_dtype(self) -> str:
        return {"TEXT": "object", "INTEGER": "Int64", "REAL": "float64"}[self.sql_type]


def _cols(sql_type: str, unit: str, *specs: tuple[str, str]) -> tuple[Column, ...]:
    return tuple(Column(name, sql_type, unit, doc) for name, doc in specs)


IDENTITY_COLUMNS = (
    Column("ID_x", "TEXT", "", "design name, unique within (kernel, device, benchmark)"),
    Column("kernel", "TEXT", "", "kernel under test: a KERNELS key"),
    Column("device", "TEXT", "", "device the design was built for, e.g. 'de1-fpga (aoc 16.1)'"),
    Column("benchmark", "TEXT", "", "input sequence, e.g. 'fr1_room_100' or 'tum_fr1_xyz'"),
    Column("timestamp", "TEXT", "", "when the row was measured, ISO 8601 UTC"),
)

PAPER_RESOURCE_COLUMNS = (
    _cols("REAL", "%", ("estim_logic", "compiler estimate of logic use"),
          ("estim_reg", "compiler estimate of register use"),
          ("estim_mem", "compiler estimate of memory-block use"),
          ("estim_dsp", "compiler estimate of DSP use"))
    + _cols("REAL", "", ("estim_throughput_0", "compiler throughput estimate (arbitrary units)"))
    + _cols("REAL", "ALMs", ("logic", "fitted logic (adaptive logic modules)"))
    + _cols("REAL", "bits", ("mem", "fitted on-chip memory"))
    + _cols("REAL", "M10K blocks", ("ram", "fitted RAM blocks"))
    + _cols("REAL", "blocks", ("dsp", "fitted DSP blocks"))
    + _cols("REAL", "MHz", ("fmax", "kernel clock after fitting"))
    + _cols("TEXT", "Y/N", ("fit", "Y when the design was built for the device (paper: the full "
                                    "compile fitted the FPGA; ours: the OpenCL program built)"))
)

CL_RESOURCE_COLUMNS = (
    _cols("INTEGER", "bytes",
          ("cl_local_mem_bytes", "CL_KERNEL_LOCAL_MEM_SIZE of the kernel under test"),
          ("cl_private_mem_bytes", "CL_KERNEL_PRIVATE_MEM_SIZE (per work-item)"),
          ("cl_binary_bytes", "CL_PROGRAM_BINARY_SIZES of the built program"))
    + _cols("REAL", "ms", ("cl_build_ms", "wall time of clBuildProgram"))
    + _cols("INTEGER", "work-items",
            ("cl_preferred_wg_multiple", "CL_KERNEL_PREFERRED_WORK_GROUP_SIZE_MULTIPLE"),
            ("cl_max_wg_size", "CL_KERNEL_WORK_GROUP_SIZE (largest launchable group)"))
)

# The paper's per-stage timers (mean ms per frame). Fusion = Fusion_allocate (CPU) +
# Fusion_integrate (the kernel); Raycast = Raycast_CreateDepths + Raycast_CreateICPMaps, and
# Raycast_EstimatedRaycast = Raycast_CreateICPMaps minus the constant non-ray-cast part.
STAGE_TIME_COLUMNS = _cols(
    "REAL", "ms",
    ("Tracking1", "ICP tracking of the frame"), ("Tracking2", "second tracker (unused: 0)"),
    ("Raycast", "whole ray-casting stage"), ("Raycast_CreateDepths", "min/max image"),
    ("Raycast_CreatePointCloud", "point cloud render (unused)"),
    ("Raycast_CreateICPMaps", "ray cast and ICP maps"),
    ("Raycast_EstimatedRaycast", "ray-cast kernel alone (paper's estimate)"),
    ("Raycast_ForwardRender", "forward render (unused)"),
    ("Fusion", "whole depth-fusion stage"), ("Fusion_allocate", "block allocation (CPU)"),
    ("Fusion_integrate", "integration kernel (the Combined kernel when kernel=combined)"),
    ("Total_time", "whole frame"),
    # The DE5 files' device times of a stage's kernel alone (the stage minus its host work).
    ("Tracking1_Kernel", "ICP kernel device time"),
    ("Raycast_CreateICPMaps_Kernel", "ray-casting kernel device time"),
    ("Fusion_integrate_Kernel", "fusion (or Combined) kernel device time"),
)

KERNEL_TIME_COLUMNS = (
    _cols("REAL", "ms", ("kernel_ms", "mean device time per frame of the kernel under test"),
          ("kernel_ms_median", "median per frame of the same (empty for a kernel "
                                                "launched several times a frame, as ICP)"), ("kernel_ms_std", "its standard deviation"),
          ("standalone_ms", "the paper's standalone kernel timer (its 'time' columns)"))
    + _cols("INTEGER", "frames", ("frames", "frames the times are averaged over"))
)

QUALITY_COLUMNS = _cols("REAL", "m", ("ate", "TUM ATE RMSE after rigid alignment"))

OUTCOME_COLUMNS = (
    Column("status", "TEXT", "", "one of STATUSES"),
    Column("error", "TEXT", "", "why the design failed (compiler or runtime message)"),
)

# Our pipeline's stages (knobfusion run's report.json "stages"), as wall-clock medians.
DSE_STAGES = ("preprocess", "track", "allocate", "fuse", "raycast", "combined", "frame")

DSE_COLUMNS = (
    _cols("TEXT", "", ("study", "the DSE study the row was measured in"),
          ("space", "the design-space file (dse/spaces/<space>.json)"),
          ("design", "canonical knob set, as `knobfusion knobs validate` prints it; ID_x is "
                     "its FNV-1a hash"),
          ("worker", "the DSE worker that measured it"),
          ("pocl_cache", "cold (POCL_KERNEL_CACHE=0: honest build times) or warm"))
    + tuple(Column(f"stage_{s}_ms_median", "REAL", "ms", f"median wall time of the {s} stage")
            for s in DSE_STAGES)
    + _cols("INTEGER", "", ("kernel_launches", "launches of the kernel under test"),
            ("tracking_failures", "frames whose tracking failed"))
    + _cols("REAL", "ms", ("kernel_launch_ms_median", "median device time per launch"))
    + _cols("REAL", "Hz", ("fps_end_to_end", "frames per second over the whole run"))
    + _cols("REAL", "s", ("wall_s", "the run's wall time (report speed.wall_s)"),
            ("eval_s", "the whole evaluation: process start, build, run, report"))
)

COLUMNS: tuple[Column, ...] = (
    IDENTITY_COLUMNS + PAPER_RESOURCE_COLUMNS + CL_RESOURCE_COLUMNS + STAGE_TIME_COLUMNS
    + KERNEL_TIME_COLUMNS + QUALITY_COLUMNS + OUTCOME_COLUMNS + DSE_COLUMNS
)
COLUMN_BY_NAME = {c.name: c for c in COLUMNS}
REQUIRED_COLUMNS = ("ID_x", "kernel", "status")  # the least one of our result files must hold
TIME_COLUMN_NAMES = tuple(c.name for c in STAGE_TIME_COLUMNS + KERNEL_TIME_COLUMNS[:-1])

# The paper's knob names per kernel, in its CSV order (columns are KNOB_PREFIX + name).
_PAPER_KNOB_STEMS = {
    "depth_fusion": ("simd", "compute_units", "xyz_loop", "entryid_loop", "entryid_num_wi",
                     "hardcode_size", "cache_voxels", "xyz_loop_flat", "xyz_unroll",
                     "entryid_unroll", "voxel_unroll", "voxel_out_unroll", "depth_local",
                     "branch_pos", "unused"),
    "raycasting": ("interpolate", "refine", "index_cache", "hash_clcache", "voxel_clcache",
                   "hardcode_size", "use_wi", "minmax"),
    "icp": ("point_interpolation", "normal_interpolation", "nabla_unroll", "hessian_unroll",
            "branch", "nabla_sumtype", "hessian_sumtype", "shift_register", "flatten_loop",
            "use_wi", "pipe_depth", "compute_units"),
    "combined": ("sdf_local", "hardcode_size", "depth_local", "entryid_loop", "xyz_loop",
                 "voxel_cache", "entryid_unroll", "xyz_flat", "xyz_unroll", "voxel_unroll",
                 "voxel_out_unroll"),
}
PAPER_KNOBS = {k: tuple(KNOB_PREFIX + n for n in v) for k, v in _PAPER_KNOB_STEMS.items()}

# Names in the paper's Tables I and III where plain CamelCase of the column would differ.
_DISPLAY_OVERRIDES = {
    "knob_simd": "SIMD", "knob_entryid_loop": "EntryIdLoop", "knob_entryid_num_wi": "EntryIdNumWI",
    "knob_entryid_unroll": "EntryIdUnroll", "knob_use_wi": "UseWI",
}


def knob_display_name(column: str) -> str:
    """'knob_cache_voxels' -> 'CacheVoxels' (the paper's Table I/III name)."""
    if column in _DISPLAY_OVERRIDES:
        return _DISPLAY_OVERRIDES[column]
    stem = column[len(KNOB_PREFIX):] if column.startswith(KNOB_PREFIX) else column
    return "".join(part[:1].upper() + part[1:] for part in stem.split("_") if part)


KNOB_DISPLAY_NAMES = {
    col: knob_display_name(col) for cols in PAPER_KNOBS.values() for col in cols
}


def knob_columns(columns) -> list[str]:
    """The knob columns among `columns`, in their order."""
    return [c for c in columns if str(c).startswith(KNOB_PREFIX)]


def sqlite_create_table(knobs: list[str]) -> str:
    """CREATE TABLE statement for the results table with the given knob columns."""
    defs = [f'"{c.name}" {c.sql_type}' for c in COLUMNS] + [f'"{k}" REAL' for k in knobs]
    return f'CREATE TABLE IF NOT EXISTS "{SQLITE_TABLE}" ({", ".join(defs)})'
