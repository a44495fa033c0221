"""Design-space exploration (`knobfusion dse`, `python -m knobfusion.dse`).

space (space files: knobs, value lists, rules), sampling (full, random, Latin-hypercube
plans), evaluate (one design = one `knobfusion run` of the benchmark, read into a
results_schema row), store (results and claim tables in SQLite or PostgreSQL), study (the
Optuna study: NSGA-II / TPE, multi-objective), worker (the resumable, shareable loop),
export (CSV / SQLite for `knobfusion analyze`), binary_check (space files against the
binary's own rules), cli.
"""
