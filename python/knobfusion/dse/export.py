"""Writing a store's results table as the CSV and SQLite files the analysis reads
(results_io's layout), each replaced atomically: a reader never sees half a file."""
from __future__ import annotations

import os
import tempfile
from pathlib import Path

from ..analysis import results_io


def _atomic(path: Path, write) -> None:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
    os.close(fd)
    try:
        write(Path(tmp))
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def results_frame(store, study: str | None = None):
    """The store's rows (one study's, or all), sorted by study, kernel and design."""
    table = store.results(study)
    return table.sort_values(["study", "kernel", "ID_x"], kind="stable").reset_index(drop=True)


def export_csv(store, path, study: str | None = None) -> int:
    table = results_frame(store, study)
    _atomic(path, lambda tmp: results_io.write_results_csv(table, tmp))
    return len(table)


def export_sqlite(store, path, study: str | None = None) -> int:
    table = results_frame(store, study)

    def write(tmp: Path) -> None:
        tmp.unlink()  # write_results_sqlite appends: start from an empty file
        results_io.write_results_sqlite(table, tmp)

    _atomic(path, write)
    return len(table)
