"""Reading and writing design-space result tables in the results_schema layout.

Reads the paper's published CSVs (seed_dse/<board>/<version>/<benchmark>/<kernel>_<fpga|cpu>.csv)
and our own result files (CSV with the schema's headers, or SQLite table `results`), and
returns one DataFrame with the schema's columns and types. Bad input raises ResultsError
naming the file, the line (1 = CSV header) and the field.
"""
from __future__ import annotations

import sqlite3
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from . import results_schema as rs
from .paper_csv import is_paper_layout, paper_to_schema


class ResultsError(ValueError):
    """A result file that cannot be read: names the file, the line (0 = whole file), the field."""

    def __init__(self, path, line: int, what: str, field_name: str | None = None):
        where = f"{path}:{line}" if line else str(path)
        super().__init__(f"{where}: {field_name + ': ' if field_name else ''}{what}")
        self.path, self.line, self.field = str(path), line, field_name


@dataclass
class LoadedResults:
    table: pd.DataFrame
    sources: list[str] = field(default_factory=list)
    skipped: list[tuple[str, str]] = field(default_factory=list)  # (path, why)
    # Columns of the paper's files that the schema does not know: kept in the table (after the
    # knobs), reported once each with the first file that has them.
    unknown_columns: dict[str, str] = field(default_factory=dict)

    def unknown_columns_note(self) -> str:
        if not self.unknown_columns:
            return ""
        return "columns not in results_schema, kept as they are: " + ", ".join(
            f"{c} (first in {Path(p).name})" for c, p in self.unknown_columns.items())


SQLITE_SUFFIXES = (".sqlite", ".sqlite3", ".db")


def load_results(paths) -> LoadedResults:
    """Reads files and folders (recursively: *.csv and SQLite files) into one table."""
    frames, out = [], LoadedResults(table=empty_table())
    for given in map(Path, paths):
        if not given.exists():
            raise ResultsError(given, 0, "no such file or folder")
        for path, explicit in _expand(given):
            try:
                frames.append(read_results_file(path))
                out.sources.append(str(path))
                for c in extra_columns(frames[-1]):
                    out.unknown_columns.setdefault(c, str(path))
            except _NotADesignTable as e:
                if explicit:
                    raise ResultsError(path, 0, str(e)) from None
                out.skipped.append((str(path), str(e)))
    if frames:
        out.table = _concat(frames)
    return out


def read_results_file(path) -> pd.DataFrame:
    path = Path(path)
    if path.suffix.lower() in SQLITE_SUFFIXES:
        return read_results_sqlite(path)
    return read_results_csv(path)


def read_results_csv(path) -> pd.DataFrame:
    """A paper CSV or one of ours (told apart by our 'kernel' column)."""
    path = Path(path)
    try:
        raw = pd.read_csv(path, dtype=str, keep_default_na=False)
    except pd.errors.EmptyDataError:
        raise ResultsError(path, 0, "empty file (no header line)") from None
    except (pd.errors.ParserError, UnicodeDecodeError) as e:
        raise ResultsError(path, 0, f"not a readable CSV: {e}") from None
    raw = raw.replace("", None)
    if is_paper_layout(raw.columns):
        if "ID_x" not in raw.columns and "ID" not in raw.columns:
            raise _NotADesignTable("not a design table: no ID_x column")
        raw = paper_to_schema(raw, path, ResultsError)
        return coerce(raw, path, first_line=2, keep_unknown=True)
    return coerce(raw, path, first_line=2)


def read_results_sqlite(path) -> pd.DataFrame:
    path = Path(path)
    try:
        with sqlite3.connect(f"file:{path}?mode=ro", uri=True) as db:
            tables = [r[0] for r in db.execute("SELECT name FROM sqlite_master WHERE type='table'")]
            if rs.SQLITE_TABLE not in tables:
                raise ResultsError(path, 0, f"no table '{rs.SQLITE_TABLE}' (tables: {tables})")
            raw = pd.read_sql_query(f'SELECT * FROM "{rs.SQLITE_TABLE}"', db)
    except sqlite3.DatabaseError as e:
        raise ResultsError(path, 0, f"not a readable SQLite file: {e}") from None
    return coerce(raw.astype(object).where(raw.notna(), None), path, first_line=1)


def empty_table(knobs=()) -> pd.DataFrame:
    cols = {c.name: pd.Series(dtype=c.pandas_dtype) for c in rs.COLUMNS}
    cols.update({k: pd.Series(dtype="float64") for k in knobs})
    return pd.DataFrame(cols)


def extra_columns(table: pd.DataFrame) -> list[str]:
    """The columns of a read table that are neither the schema's nor knobs."""
    return [c for c in table.columns if c not in rs.COLUMN_BY_NAME
            and not str(c).startswith(rs.KNOB_PREFIX)]


def coerce(raw: pd.DataFrame, path, first_line: int, keep_unknown: bool = False) -> pd.DataFrame:
    """Checks columns and values against the schema; returns the typed table. Our own files
    must not have unknown columns (a writer's bug); the paper's (keep_unknown) may: they are
    kept after the knobs, numbers where every value is one, else text."""
    unknown = extra_columns(raw)
    if unknown and not keep_unknown:
        raise ResultsError(path, 1, f"unknown columns {unknown} (not in results_schema, no "
                                    f"'{rs.KNOB_PREFIX}' prefix)")
    missing = [c for c in rs.REQUIRED_COLUMNS if c not in raw.columns]
    if missing:
        raise ResultsError(path, 1, f"missing required columns {missing}")
    knobs = rs.knob_columns(raw.columns)
    out = empty_table(knobs).reindex(range(len(raw)))
    for name in raw.columns:
        col = rs.COLUMN_BY_NAME.get(name)
        kind = col.sql_type if col else "REAL"
        out[name] = _typed(raw[name].reset_index(drop=True), kind, path, name, first_line)
    for name in unknown:
        numbers = pd.to_numeric(raw[name].reset_index(drop=True), errors="coerce")
        text = raw[name].reset_index(drop=True)
        out[name] = numbers if numbers.notna().sum() == text.notna().sum() else text
    _check_values(out, path, first_line)
    return out[[c.name for c in rs.COLUMNS] + knobs + unknown]


def _typed(values: pd.Series, kind: str, path, name: str, first_line: int) -> pd.Series:
    if kind == "TEXT":
        return values.map(lambda v: None if pd.isna(v) else str(v)).astype(object)
    numbers = pd.to_numeric(values, errors="coerce")
    bad = numbers.isna() & values.notna()
    if bad.any():
        i = int(np.flatnonzero(bad.to_numpy())[0])
        raise ResultsError(path, first_line + i, f"not a number: {values.iloc[i]!r}", name)
    if kind == "INTEGER":
        frac = numbers.notna() & (numbers != np.round(numbers))
        if frac.any():
            i = int(np.flatnonzero(frac.to_numpy())[0])
            raise ResultsError(path, first_line + i, f"not an integer: {values.iloc[i]!r}", name)
        return numbers.astype("Int64")
    return numbers.astype("float64")


def _check_values(t: pd.DataFrame, path, first_line: int) -> None:
    checks = [
        ("ID_x", t["ID_x"].isna(), "empty design name"),
        ("kernel", t["kernel"].isna(), "empty kernel"),
        ("status", ~t["status"].isin(rs.STATUSES), f"must be one of {list(rs.STATUSES)}"),
        ("fit", t["fit"].notna() & ~t["fit"].isin(["Y", "N"]), "must be Y or N"),
    ]
    for name, bad, what in checks:
        if bad.any():
            i = int(np.flatnonzero(bad.to_numpy())[0])
            raise ResultsError(path, first_line + i, f"{what} (got {t[name].iloc[i]!r})", name)


def _expand(given: Path):
    if given.is_file():
        yield given, True
        return
    for p in sorted(given.rglob("*")):
        if p.is_file() and (p.suffix.lower() == ".csv" or p.suffix.lower() in SQLITE_SUFFIXES):
            yield p, False


def _concat(frames: list[pd.DataFrame]) -> pd.DataFrame:
    knobs = list(dict.fromkeys(k for f in frames for k in rs.knob_columns(f.columns)))
    extras = list(dict.fromkeys(c for f in frames for c in extra_columns(f)))
    aligned = [f.reindex(columns=[c.name for c in rs.COLUMNS] + knobs + extras) for f in frames]
    table = pd.concat(aligned, ignore_index=True)
    for c in rs.COLUMNS:
        table[c.name] = table[c.name].astype(c.pandas_dtype)
    return table


class _NotADesignTable(Exception):
    pass


def write_results_csv(table: pd.DataFrame, path) -> None:
    """Writes rows in schema order (validating them first)."""
    typed = coerce(table, path, first_line=2)
    typed.to_csv(path, index=False)


def write_results_sqlite(table: pd.DataFrame, path) -> None:
    """Appends rows to the `results` table, adding knob columns the table lacks."""
    typed = coerce(table, path, first_line=1)
    knobs = rs.knob_columns(typed.columns)
    with sqlite3.connect(path) as db:
        db.execute(rs.sqlite_create_table(knobs))
        have = {r[1] for r in db.execute(f'PRAGMA table_info("{rs.SQLITE_TABLE}")')}
        for k in knobs:
            if k not in have:
                db.execute(f'ALTER TABLE "{rs.SQLITE_TABLE}" ADD COLUMN "{k}" REAL')
        cols = ", ".join(f'"{c}"' for c in typed.columns)
        marks = ", ".join("?" for _ in typed.columns)
        rows = typed.astype(object).where(typed.notna(), None).itertuples(index=False)
        db.executemany(f'INSERT INTO "{rs.SQLITE_TABLE}" ({cols}) VALUES ({marks})',
                       [tuple(_plain(v) for v in r) for r in rows])


def _plain(v):
    return v.item() if hasattr(v, "item") else v
