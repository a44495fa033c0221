"""`python -m knobfusion.analysis.analyze RESULTS... --out DIR`: LASSO, Pareto fronts and figures of
design-space results (the paper's CSVs or ours, CSV files, folders or SQLite files), written
as DIR/report.md and DIR/figures/*.png. `knobfusion analyze` runs this."""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from . import results_schema as rs
from .paper_table3 import TABLE3_BENCHMARK, TABLE3_DEVICE, is_table3_group
from .results_io import ResultsError, load_results


def parse_args(argv):
    p = argparse.ArgumentParser(prog="knobfusion analyze", description=__doc__.split("\n\n")[0])
    p.add_argument("results", nargs="+", metavar="RESULTS",
                   help="result CSV files, folders of them (searched recursively) or SQLite files")
    p.add_argument("--out", required=True, type=Path, help="folder for report.md and figures/")
    p.add_argument("--kernel", action="append", metavar="K",
                   help=f"analyse only kernel K (repeatable): one of {list(rs.KERNELS)}")
    p.add_argument("--benchmark", action="append", metavar="B", help="only benchmark B")
    p.add_argument("--device", action="append", metavar="D", help="only device D")
    p.add_argument("--top-k", type=int, default=5, help="LASSO terms listed per model (5)")
    p.add_argument("--folds", type=int, default=10, help="cross-validation folds (10)")
    p.add_argument("--shuffle-seed", type=int, default=None,
                   help="shuffle the folds with this seed (default: consecutive folds)")
    p.add_argument("--paper-table3", action="store_true",
                   help="compare with the paper's Table III (needs seed_dse de1/16.1/fr1_room_100)")
    args = p.parse_args(argv)
    if args.top_k < 1 or args.folds < 3:
        p.error("--top-k must be >= 1 and --folds >= 3")
    return args


def _select(table, column, wanted, what):
    if not wanted:
        return table
    missing = sorted(set(wanted) - set(table[column].dropna()))
    if missing:
        have = sorted(set(table[column].dropna()))
        raise ValueError(f"no rows with {what} {missing} in the inputs (they hold {have})")
    return table[table[column].isin(wanted)]


def main(argv=None) -> int:
    args = parse_args(sys.argv[1:] if argv is None else argv)
    try:
        loaded = load_results(args.results)
        if loaded.unknown_columns:
            print(f"knobfusion analyze: note: {loaded.unknown_columns_note()}", file=sys.stderr)
        for column, wanted in (("kernel", args.kernel), ("benchmark", args.benchmark),
                               ("device", args.device)):
            loaded.table = _select(loaded.table, column, wanted, column)
        if args.paper_table3 and not any(is_table3_group(d, b) for d, b in zip(
                loaded.table["device"], loaded.table["benchmark"])):
            raise ValueError(f"--paper-table3 needs the paper's DE1 {TABLE3_BENCHMARK} results "
                             f"(device {TABLE3_DEVICE}) among the inputs")
        from . import lasso  # scikit-learn and matplotlib load slowly: only once input is good
        from .report import ReportOptions, build_report

        opts = ReportOptions(top_k=args.top_k, paper_table3=args.paper_table3,
                             recipe=lasso.LassoRecipe(n_folds=args.folds,
                                                      shuffle_seed=args.shuffle_seed))
        report = build_report(loaded, args.results, args.out, opts)
    except (ResultsError, ValueError, OSError) as e:
        print(f"knobfusion analyze: error: {e}", file=sys.stderr)
        return 1
    print(f"wrote {report}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
