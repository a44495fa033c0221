"""Where a DSE keeps its state: a results table (results_schema's columns) and a claim table,
in one SQLite file or one PostgreSQL database (the one Optuna's study lives in).

No design is measured twice and none is lost: a worker first claims a design by inserting
(study, design hash) into dse_claims, whose primary key lets exactly one insert win however
many workers race (INSERT ... ON CONFLICT DO NOTHING, then read the row count). The result row
and the claim's state 'done' are then written in one transaction, so a run killed at any point
leaves either a finished design or a claim still 'running' under its worker's name, which that
worker (or, after --reclaim-stale, any worker) takes up again on restart.
"""
from __future__ import annotations

import contextlib
import fcntl
import sqlite3
import time
import zlib
from pathlib import Path

import pandas as pd

from ..analysis import results_schema as rs

CLAIMS = "dse_claims"
_CLAIMS_DDL = (f'CREATE TABLE IF NOT EXISTS {CLAIMS} (study TEXT NOT NULL, design_hash TEXT NOT '
               f'NULL, kernel TEXT, design TEXT, space TEXT, worker TEXT, state TEXT, claimed_at '
               f'REAL, heartbeat REAL, told INTEGER DEFAULT 0, PRIMARY KEY (study, design_hash))')
RUNNING, DONE, REJECTED = "running", "done", "rejected"  # rejected: an invalid proposal


def is_postgres(url: str) -> bool:
    return url.startswith(("postgresql://", "postgres://", "postgresql+psycopg2://"))


def optuna_url(url: str) -> str:
    """The SQLAlchemy URL Optuna's RDBStorage needs for the same database (psycopg2 named:
    SQLAlchemy 2.1 would otherwise look for psycopg 3)."""
    if is_postgres(url):
        return "postgresql+psycopg2://" + url.split("://", 1)[1]
    return f"sqlite:///{Path(url).resolve()}"


class Store:
    """Shared by the SQLite and PostgreSQL flavours; SQL is written with '?' placeholders."""

    placeholder = "?"

    def __init__(self, conn):
        self.conn = conn

    # -- flavour hooks ------------------------------------------------------------------
    def _begin(self, cur, exclusive_for: str | None) -> None:
        raise NotImplementedError

    def _sql_type(self, sql_type: str) -> str:
        return sql_type

    def _columns(self, cur, table: str) -> set[str]:
        raise NotImplementedError

    # -- helpers -----------------------------------------------------------------------------
    def _q(self, sql: str) -> str:
        return sql.replace("?", self.placeholder)

    def _transaction(self, study: str | None = None):
        return _Transaction(self, study)

    def exclusive(self, name: str):
        """A lock across processes for work outside our tables, such as Optuna creating its
        schema in a fresh database (two workers doing that at once collide)."""
        raise NotImplementedError

    def ensure_tables(self, knob_columns) -> None:
        defs = [f'"{c.name}" {self._sql_type(c.sql_type)}' for c in rs.COLUMNS]
        with self._transaction("__schema__") as cur:
            cur.execute(f'CREATE TABLE IF NOT EXISTS "{rs.SQLITE_TABLE}" ({", ".join(defs)})')
            cur.execute(f'CREATE UNIQUE INDEX IF NOT EXISTS results_study_design ON '
                        f'"{rs.SQLITE_TABLE}" (study, "ID_x")')
            cur.execute(_CLAIMS_DDL)
            have = self._columns(cur, rs.SQLITE_TABLE)
            for c in rs.COLUMNS:  # a table made by an older schema gains the new columns
                if c.name not in have:
                    cur.execute(f'ALTER TABLE "{rs.SQLITE_TABLE}" ADD COLUMN "{c.name}" '
                                f'{self._sql_type(c.sql_type)}')
            for k in sorted(set(knob_columns) - have):
                cur.execute(f'ALTER TABLE "{rs.SQLITE_TABLE}" ADD COLUMN "{k}" '
                            f'{self._sql_type("REAL")}')

    # -- claims ------------------------------------------------------------------------------
    def claim(self, study, design_hash, kernel, design, space, worker, budget=None,
              rejected=False) -> str:
        """'claimed' (ours now), 'taken' (someone's already) or 'full' (`budget` designs,
        not counting rejected ones, are claimed). rejected: an invalid design, recorded only."""
        now = time.time()
        with self._transaction(study if budget is not None else None) as cur:
            if budget is not None:
                cur.execute(self._q(f"SELECT COUNT(*) FROM {CLAIMS} WHERE study = ? AND "
                                    f"state <> ?"), (study, REJECTED))
                if cur.fetchone()[0] >= budget:
                    return "full"
            cur.execute(self._q(
                f"INSERT INTO {CLAIMS} (study, design_hash, kernel, design, space, worker, state, "
                f"claimed_at, heartbeat, told) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, 0) "
                f"ON CONFLICT (study, design_hash) DO NOTHING"),
                (study, design_hash, kernel, design, space, worker,
                 REJECTED if rejected else RUNNING, now, now))
            return "claimed" if cur.rowcount == 1 else "taken"

    def heartbeat(self, study, design_hash, worker) -> None:
        with self._transaction() as cur:
            cur.execute(self._q(f"UPDATE {CLAIMS} SET heartbeat = ? WHERE study = ? AND "
                                f"design_hash = ? AND worker = ?"),
                        (time.time(), study, design_hash, worker))

    def unfinished(self, study, worker, stale_after_s: float | None = None) -> list[dict]:
        """Claims left 'running' by this worker (a killed run), and with stale_after_s those
        of any worker whose heartbeat is older, which this call hands over to `worker`."""
        with self._transaction(study) as cur:
            if stale_after_s is not None:
                cur.execute(self._q(f"UPDATE {CLAIMS} SET worker = ?, heartbeat = ? WHERE "
                                    f"study = ? AND state = ? AND heartbeat < ?"),
                            (worker, time.time(), study, RUNNING, time.time() - stale_after_s))
            cur.execute(self._q(f"SELECT design_hash, kernel, design, space FROM {CLAIMS} "
                                f"WHERE study = ? AND worker = ? AND state = ? "
                                f"ORDER BY claimed_at"), (study, worker, RUNNING))
            return [dict(zip(("design_hash", "kernel", "design", "space"), r))
                    for r in cur.fetchall()]

    def claims(self, study) -> pd.DataFrame:
        with self._transaction() as cur:
            cur.execute(self._q(f"SELECT * FROM {CLAIMS} WHERE study = ?"), (study,))
            names = [d[0] for d in cur.description]
            return pd.DataFrame(cur.fetchall(), columns=names)

    def count_claims(self, study, valid_only=False) -> int:
        with self._transaction() as cur:
            cur.execute(self._q(f"SELECT COUNT(*) FROM {CLAIMS} WHERE study = ? AND state <> ?"),
                        (study, REJECTED if valid_only else ""))
            return int(cur.fetchone()[0])

    # -- results -----------------------------------------------------------------------------
    def finish(self, study, design_hash, worker, row: dict) -> None:
        """Writes the design's result row and closes its claim, atomically."""
        cols = list(row)
        names = ", ".join(f'"{c}"' for c in cols)
        marks = ", ".join("?" for _ in cols)
        with self._transaction() as cur:
            cur.execute(self._q(f'INSERT INTO "{rs.SQLITE_TABLE}" ({names}) VALUES ({marks})'),
                        tuple(row[c] for c in cols))
            cur.execute(self._q(f"UPDATE {CLAIMS} SET state = ?, heartbeat = ? WHERE study = ? "
                                f"AND design_hash = ? AND state = ?"),
                        (DONE, time.time(), study, design_hash, RUNNING))

    def mark_told(self, study, design_hash) -> None:
        with self._transaction() as cur:
            cur.execute(self._q(f"UPDATE {CLAIMS} SET told = 1 WHERE study = ? AND "
                                f"design_hash = ?"), (study, design_hash))

    def untold(self, study, worker) -> list[str]:
        """Finished designs of this worker whose Optuna trial was not yet written."""
        with self._transaction() as cur:
            cur.execute(self._q(f"SELECT design_hash FROM {CLAIMS} WHERE study = ? AND "
                                f"worker = ? AND state = ? AND told = 0"), (study, worker, DONE))
            return [r[0] for r in cur.fetchall()]

    def results(self, study: str | None = None) -> pd.DataFrame:
        with self._transaction() as cur:
            where = " WHERE study = ?" if study is not None else ""
            cur.execute(self._q(f'SELECT * FROM "{rs.SQLITE_TABLE}"{where}'),
                        (study,) if study is not None else ())
            names = [d[0] for d in cur.description]
            return pd.DataFrame(cur.fetchall(), columns=names)

    def result(self, study, design_hash) -> dict | None:
        with self._transaction() as cur:
            cur.execute(self._q(f'SELECT * FROM "{rs.SQLITE_TABLE}" WHERE study = ? AND '
                                f'"ID_x" = ?'), (study, design_hash))
            r = cur.fetchone()
            return dict(zip([d[0] for d in cur.description], r)) if r else None

    def close(self) -> None:
        self.conn.close()


class _Transaction:
    def __init__(self, store: Store, exclusive_for: str | None):
        self.store, self.exclusive_for = store, exclusive_for

    def __enter__(self):
        self.cur = self.store.conn.cursor()
        self.store._begin(self.cur, self.exclusive_for)
        return self.cur

    def __exit__(self, kind, value, tb):
        if kind is None:
            self.store.conn.commit()
        else:
            self.store.conn.rollback()
        self.cur.close()
        return False


class SqliteStore(Store):
    def __init__(self, path):
        conn = sqlite3.connect(str(path), timeout=120, isolation_level=None)
        conn.execute("PRAGMA journal_mode=WAL")
        super().__init__(conn)

    def _begin(self, cur, exclusive_for):
        cur.execute("BEGIN IMMEDIATE")  # one writer at a time: claims and budgets serialise

    def _columns(self, cur, table):
        cur.execute(f'PRAGMA table_info("{table}")')
        return {r[1] for r in cur.fetchall()}

    @contextlib.contextmanager
    def exclusive(self, name: str):
        path = self.conn.execute("PRAGMA database_list").fetchone()[2] + ".lock"
        with open(path, "a") as f:
            fcntl.flock(f, fcntl.LOCK_EX)
            try:
                yield
            finally:
                fcntl.flock(f, fcntl.LOCK_UN)


class PostgresStore(Store):
    placeholder = "%s"

    def __init__(self, url):
        import psycopg2  # only needed for PostgreSQL

        super().__init__(psycopg2.connect(url.replace("postgresql+psycopg2://", "postgresql://")))

    def _begin(self, cur, exclusive_for):
        if exclusive_for is not None:  # serialises budget checks and schema changes per study
            cur.execute("SELECT pg_advisory_xact_lock(%s)", (zlib.crc32(exclusive_for.encode()),))

    @contextlib.contextmanager
    def exclusive(self, name: str):
        key = zlib.crc32(f"exclusive:{name}".encode())
        with self.conn.cursor() as cur:
            cur.execute("SELECT pg_advisory_lock(%s)", (key,))  # held by the session
        self.conn.commit()
        try:
            yield
        finally:
            with self.conn.cursor() as cur:
                cur.execute("SELECT pg_advisory_unlock(%s)", (key,))
            self.conn.commit()

    def _sql_type(self, sql_type):
        return {"TEXT": "TEXT", "INTEGER": "BIGINT", "REAL": "DOUBLE PRECISION"}[sql_type]

    def _columns(self, cur, table):
        cur.execute("SELECT column_name FROM information_schema.columns WHERE table_name = %s",
                    (table,))
        return {r[0] for r in cur.fetchall()}


def open_store(url: str) -> Store:
    """A PostgreSQL URL (postgresql://user@host:port/db) or the path of a SQLite file."""
    return PostgresStore(url) if is_postgres(url) else SqliteStore(url)
