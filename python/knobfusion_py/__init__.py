"""knobfusion's Python side: design-space exploration driver and analysis.

Analysis modules: results_schema (the result-row columns: the single source of truth),
results_io / paper_csv (read and write result tables, the paper's CSVs included), objectives
(which time, resource and accuracy columns are analysed), lasso (the paper's LASSO recipe),
pareto (exact and epsilon-Pareto fronts), plots, report, paper_table3 / table3_report
(comparison with the paper's Table III) and analyze (the CLI behind `knobfusion analyze`).

The design-space exploration driver is the dse subpackage (`knobfusion dse`): space files,
plans and Optuna searches, the resumable SQLite / PostgreSQL store, the per-design benchmark
run, and `dse compare` against the CPU backend.
"""
