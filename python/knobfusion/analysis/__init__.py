"""Analysis of design-space results (`knobfusion analyze`, `python -m knobfusion.analysis`).

results_schema (the result-row columns: the single source of truth), results_io / paper_csv
(read and write result tables, the paper's CSVs included), objectives (which time, resource
and accuracy columns are analysed), lasso (the paper's LASSO recipe), pareto (exact and
epsilon-Pareto fronts), plots, report, paper_table3 / table3_report (comparison with the
paper's Table III) and analyze (the command line). None of them needs the C++ module.
"""
