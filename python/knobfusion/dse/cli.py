"""`python -m knobfusion.dse` (`knobfusion dse`): design-space exploration.

  run     measure the designs of one or more space files (full enumeration, random or LHS
          plans, or an Optuna NSGA-II / TPE search) into a store: a SQLite file, or a
          PostgreSQL database that several workers share; resumable
  spaces  list space files with their combination and valid counts (--check against the
          binary's rules)
  plan    print the designs a plan would measure
  export  write a store's results as CSV and/or SQLite for `knobfusion analyze`
  status  a study's claims and results by state
  compare the best and worst measured design per kernel against the CPU backend (Markdown)
"""
from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
from pathlib import Path

from . import sampling, study as optuna_study
from .evaluate import Benchmark, BinaryEvaluator
from .export import export_csv, export_sqlite
from .kernel_spaces import default_binary
from .space import SpaceError, load_space
from .store import open_store

METHODS = sampling.METHODS + ("list",) + optuna_study.SAMPLERS


def shared_data_dir(binary: str) -> Path:
    """The shared data folder the binary reads (KF_DATA_DIR or its built-in default)."""
    try:
        out = subprocess.run([binary, "info", "--data-dir"], capture_output=True, text=True,
                             timeout=60, check=True).stdout
    except (OSError, subprocess.SubprocessError) as e:
        raise ValueError(f"cannot ask {binary} for its data folder: {e}") from None
    return Path(out.strip())


def device_label(binary: str, device: str | None) -> str:
    """'PoCL / pthread-skylake-avx512-...' from `knobfusion devices` (the --device one)."""
    try:
        out = subprocess.run([binary, "devices"], capture_output=True, text=True, timeout=60,
                             check=True).stdout
    except (OSError, subprocess.SubprocessError) as e:
        raise ValueError(f"cannot list OpenCL devices with {binary} devices: {e}") from None
    lines = [ln.strip() for ln in out.splitlines() if re.match(r"^\s*\d+:\d+\s", ln)]
    if device:
        lines = [ln for ln in lines if ln.startswith(device + " ") or device in ln]
    if not lines:
        raise ValueError(f"no OpenCL device{' matching ' + device if device else ''} "
                         f"in `{binary} devices`")
    name = re.sub(r"^\d+:\d+\s+", "", lines[0]).split(" (")[0]
    return name.replace("Portable Computing Language", "PoCL")


def _add_run(sub):
    p = sub.add_parser("run", help="measure designs into a store (resumable)")
    p.add_argument("--db", required=True, help="SQLite file or postgresql:// URL")
    p.add_argument("--study", required=True, help="study name (claims and Optuna study)")
    p.add_argument("--space", action="append", required=True, type=Path, metavar="FILE",
                   help="space file (repeatable for planned methods: interleaved)")
    p.add_argument("--method", choices=METHODS, default="lhs")
    p.add_argument("-n", type=int, default=None,
                   help="designs per space (full/random/lhs; default all) or budget (samplers)")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--designs", type=Path, default=None, metavar="FILE",
                   help="--method list: the designs to measure, one knob set a line "
                        "(kernel:knob=value,...)")
    p.add_argument("--worker", default=None, help="this worker's name (default host:device)")
    p.add_argument("--binary", default=default_binary())
    p.add_argument("--input", default=None,
                   help="benchmark input (default tum_fr1_xyz in the binary's shared data "
                        "folder: `knobfusion info --data-dir`)")
    p.add_argument("--frames", type=int, default=100)
    p.add_argument("--benchmark-name", default="", help="benchmark column (default <input>_N)")
    p.add_argument("--device", default=None, help="OpenCL device of `knobfusion run --device`")
    p.add_argument("--device-label", default=None, help="device column (default its name)")
    p.add_argument("--timeout", type=float, default=900.0, help="seconds per design (900)")
    p.add_argument("--warm-cache", action="store_true",
                   help="keep PoCL's kernel cache (default POCL_KERNEL_CACHE=0: honest builds)")
    p.add_argument("--resource", default=optuna_study.DEFAULT_RESOURCE,
                   help=f"resource objective column ({optuna_study.DEFAULT_RESOURCE})")
    p.add_argument("--reclaim-stale", type=float, default=None, metavar="S",
                   help="also take over other workers' claims without a heartbeat for S s")
    p.add_argument("--csv", type=Path, default=None, help="keep this CSV export up to date")
    p.add_argument("--no-progress", action="store_true")
    p.add_argument("--fake", default=None, metavar="SLEEP[:FAIL_EVERY]",
                   help="tests: a fake evaluator instead of the binary")


def _run(args) -> int:
    from .worker import Worker, WorkerConfig

    spaces = [load_space(p, args.binary) for p in args.space]
    designs = []
    if args.method == "list":
        if args.designs is None:
            raise ValueError("--method list needs --designs FILE")
        designs = [ln.strip() for ln in args.designs.read_text().splitlines()
                   if ln.strip() and not ln.startswith("#")]
    if args.fake is not None:
        from .fake import FakeEvaluator

        args.input = args.input or "tum_fr1_xyz"  # a fake run reads nothing
        sleep, _, every = args.fake.partition(":")
        evaluator = FakeEvaluator(float(sleep or 0), int(every or 0))
        label = args.device_label or "fake"
    else:
        if not Path(args.binary).exists():
            raise ValueError(f"knobfusion binary not found at {args.binary} (--binary)")
        if args.input is None:  # fr1/xyz in the binary's shared data folder
            args.input = str(shared_data_dir(args.binary) / "tum_fr1_xyz")
        bench = Benchmark(args.input, args.frames, args.benchmark_name)
        evaluator = BinaryEvaluator(args.binary, bench, args.device, args.timeout,
                                    args.warm_cache)
        label = args.device_label or device_label(args.binary, args.device)
    bench_label = Benchmark(args.input, args.frames, args.benchmark_name).label
    store = open_store(args.db)
    try:
        worker = Worker(WorkerConfig(
            store_url=args.db, study=args.study, spaces=spaces, method=args.method, n=args.n,
            seed=args.seed, worker=args.worker or f"{os.uname().nodename}:{label}",
            device_label=label, benchmark_label=bench_label, resource=args.resource,
            reclaim_stale_s=args.reclaim_stale, csv_out=args.csv,
            progress=not args.no_progress, designs=designs), store, evaluator)
        done = worker.run()
    finally:
        store.close()
    print(f"dse: this worker measured {done} designs; study {args.study} in {args.db}")
    return 0


def _spaces(args) -> int:
    from .binary_check import check_space

    bad = 0
    for path in args.files:
        s = load_space(path, args.binary)
        n_valid = len(s.valid_values)
        want = s.expected
        note = "" if want.get("valid", n_valid) == n_valid else f" (file expects {want['valid']})"
        print(f"{s.name}: {s.kernel}, {s.combinations} combinations, {n_valid} valid{note}")
        bad += bool(note)
        if args.check:
            problem = check_space(s, args.binary)
            print(f"  binary: {problem or 'agrees'}")
            bad += bool(problem)
    return 1 if bad else 0


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="knobfusion dse", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="command", required=True)
    _add_run(sub)
    sp = sub.add_parser("spaces", help="list space files and their valid counts")
    sp.add_argument("files", nargs="+", type=Path)
    sp.add_argument("--check", action="store_true", help="compare with the binary's rules")
    sp.add_argument("--binary", default=default_binary())
    pl = sub.add_parser("plan", help="print the designs a plan measures")
    pl.add_argument("--space", action="append", required=True, type=Path)
    pl.add_argument("--method", choices=sampling.METHODS, default="lhs")
    pl.add_argument("-n", type=int, default=None)
    pl.add_argument("--seed", type=int, default=1)
    pl.add_argument("--binary", default=default_binary())
    ex = sub.add_parser("export", help="write a store's results as CSV / SQLite")
    ex.add_argument("--db", required=True)
    ex.add_argument("--study", default=None, help="only this study (default all)")
    ex.add_argument("--csv", type=Path)
    ex.add_argument("--sqlite", type=Path)
    st = sub.add_parser("status", help="a study's claims and results")
    st.add_argument("--db", required=True)
    st.add_argument("--study", required=True)
    sub.add_parser("compare", add_help=False,
                   help="best / worst design per kernel vs the CPU backend (see compare --help)")
    argv = sys.argv[1:] if argv is None else list(argv)
    if argv[:1] == ["compare"]:
        from .compare import main as compare_main

        return compare_main(argv[1:])
    args = p.parse_args(argv)
    try:
        if args.command == "run":
            return _run(args)
        if args.command == "spaces":
            return _spaces(args)
        if args.command == "plan":
            spaces = [load_space(f, args.binary) for f in args.space]
            plans = [[(s, d) for d in sampling.plan(s, args.method, args.n, args.seed)]
                     for s in spaces]
            for s, d in sampling.interleave(plans):
                print(s.canonical(d))
            return 0
        store = open_store(args.db)
        try:
            if args.command == "export":
                if not args.csv and not args.sqlite:
                    p.error("export needs --csv and/or --sqlite")
                for path, write in ((args.csv, export_csv), (args.sqlite, export_sqlite)):
                    if path:
                        print(f"wrote {write(store, path, args.study)} rows to {path}")
                return 0
            claims = store.claims(args.study)
            rows = store.results(args.study)
            print(f"study {args.study}: {len(claims)} claims "
                  f"{claims['state'].value_counts().to_dict() if len(claims) else {}}, "
                  f"{len(rows)} result rows "
                  f"{rows['status'].value_counts().to_dict() if len(rows) else {}}")
            return 0
        finally:
            store.close()
    except (SpaceError, ValueError, OSError) as e:
        print(f"knobfusion dse: error: {e}", file=sys.stderr)
        return 1
