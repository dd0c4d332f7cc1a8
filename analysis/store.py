"""The results store: one SQLite file, one row per run.

A *run* is one method applied to one instance with one set of parameters and
one seed, either as a static solve (``kind="solve"``) or as a simulated
mission (``kind="mission"``). Its key is the SHA-256 of the canonical JSON of
``(instance content hash, method, kind, parameters, seed, toolkit version)``,
so it never depends on the order in which runs were scheduled or finished,
nor on the instance's file name, and a run by another version of the toolkit
is another run (a campaign refuses to resume a store written by another
version, :meth:`ResultsStore.versions`).

Robustness rules:

* WAL journal, ``synchronous=NORMAL``: a row committed is a row kept, even
  if the process is killed the next instant (SQLite's WAL mode makes every
  commit durable against a crash of the application; only an OS crash or a
  power cut can lose the last commits, never corrupt the file). ``FULL``
  would also fsync every commit, a disk write per run that the parent of a
  campaign would wait for;
* one writer: the campaign's parent process writes, workers only return rows;
* the key is a ``UNIQUE`` column and rows go in with ``INSERT OR IGNORE``, so a
  run can never be stored twice;
* failed runs are stored with ``status="error"`` and their error message;
* every instance a run used is stored once (table ``instances``, by content
  hash), so stored plans can be re-scored and runs rerun from the store alone
  (:mod:`analysis.verify`).

The file carries a ``meta`` table with ``format = creds-results/1``; opening a
file that is not a results store raises :class:`ValueError` (one line).
Commands that only read a store open it with ``readonly=True`` (SQLite URI
``mode=ro``): the file is never created nor written, an empty or foreign file
is refused, and a store the user may not write (``chmod a-w``) can be read.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import sqlite3
import urllib.parse
from collections.abc import Iterable, Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import pandas as pd

STORE_FORMAT = "creds-results/1"

#: Columns of the ``runs`` table, in order, with their SQLite types.
COLUMNS: tuple[tuple[str, str], ...] = (
    ("run_key", "TEXT NOT NULL"),
    ("instance_hash", "TEXT NOT NULL"),
    ("instance_name", "TEXT"),
    ("instance_group", "TEXT"),
    ("n_uavs", "INTEGER"),
    ("n_fires", "INTEGER"),
    ("method", "TEXT NOT NULL"),
    ("method_kind", "TEXT"),
    ("kind", "TEXT NOT NULL"),
    ("params", "TEXT NOT NULL"),
    ("seed", "INTEGER NOT NULL"),
    ("objective", "TEXT"),
    ("status", "TEXT NOT NULL"),
    ("mitigated", "INTEGER"),
    ("success", "INTEGER"),
    ("area", "REAL"),
    ("sum_start", "REAL"),
    ("makespan", "REAL"),
    ("quench_time", "REAL"),
    ("fer", "REAL"),
    ("completion_time", "REAL"),
    ("bound_mitigated", "REAL"),
    ("bound_value", "REAL"),
    ("bound", "TEXT"),
    ("iterations", "REAL"),
    ("converged", "INTEGER"),
    ("runtime_s", "REAL"),
    ("routes", "TEXT"),
    ("info", "TEXT"),
    ("error", "TEXT"),
    ("host", "TEXT"),
    ("finished_at", "TEXT"),
    ("toolkit_version", "TEXT"),
)
COLUMN_NAMES = tuple(c for c, _ in COLUMNS)
JSON_COLUMNS = ("params", "bound", "routes", "info")

_SCHEMA = f"""
CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS runs (
    id INTEGER PRIMARY KEY AUTOINCREMENT,
    {", ".join(f"{c} {t}" for c, t in COLUMNS)}
);
CREATE UNIQUE INDEX IF NOT EXISTS runs_key ON runs (run_key);
CREATE INDEX IF NOT EXISTS runs_instance ON runs (instance_hash, method);
CREATE TABLE IF NOT EXISTS instances (hash TEXT PRIMARY KEY, name TEXT, doc TEXT NOT NULL);
"""


def canonical_json(obj: Any) -> str:
    """Canonical JSON: sorted keys, no spaces, no NaN (``None`` instead)."""
    return json.dumps(_clean(obj), sort_keys=True, separators=(",", ":"), allow_nan=False)


def _clean(obj: Any) -> Any:
    if isinstance(obj, Mapping):
        return {str(k): _clean(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_clean(v) for v in obj]
    if hasattr(obj, "tolist") and not isinstance(obj, (str, bytes)):  # numpy scalars/arrays
        return _clean(obj.tolist())
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    if isinstance(obj, (str, int, float, bool)) or obj is None:
        return obj
    return str(obj)


def run_key(instance_hash: str, method: str, kind: str, params: Mapping[str, Any], seed: int,
            version: str | None = None) -> str:
    """Key of a run: SHA-256 of the canonical JSON of its defining fields.

    ``version`` is the toolkit version that runs it (default: this one,
    :func:`instances.toolkit_version`).
    """
    if version is None:
        from instances.result import toolkit_version

        version = toolkit_version()
    doc = {"instance": instance_hash, "method": method, "kind": kind,
           "params": dict(params), "seed": int(seed), "version": version}
    return hashlib.sha256(canonical_json(doc).encode()).hexdigest()


class ResultsStore:
    """A results store file (created if missing).

    Parameters
    ----------
    path
        The SQLite file.
    create
        Create the file if it does not exist (else a missing file is an error).
    readonly
        Open the file for reading only (SQLite URI ``mode=ro``): it must exist
        and be a results store; nothing is created or written (no schema, no
        journal-mode change), so a read-only file works. The writing methods
        then fail.

    Raises
    ------
    FileNotFoundError
        ``create=False`` (or ``readonly``) and the file does not exist.
    ValueError
        The file exists but is not a results store (an empty file included,
        when ``readonly``).
    """

    def __init__(self, path: str | os.PathLike[str], *, create: bool = True,
                 readonly: bool = False) -> None:
        self.path = Path(path)
        self.readonly = readonly
        if readonly:
            self._open_readonly()
            return
        if not self.path.exists():
            if not create:
                raise FileNotFoundError(f"{self.path}: no such results store")
            if self.path.parent and not self.path.parent.exists():
                self.path.parent.mkdir(parents=True, exist_ok=True)
        elif self.path.is_dir():
            raise ValueError(f"{self.path}: is a directory, not a results store")
        fresh = not self.path.exists() or self.path.stat().st_size == 0
        try:
            self._con = sqlite3.connect(self.path, timeout=30.0, isolation_level=None)
            if not fresh:
                self._check_format()
            self._con.execute("PRAGMA journal_mode=WAL")
            self._con.execute("PRAGMA synchronous=NORMAL")
            self._con.executescript(_SCHEMA)
            self._con.execute("INSERT OR IGNORE INTO meta (key, value) VALUES ('format', ?)",
                              (STORE_FORMAT,))
        except sqlite3.DatabaseError as exc:
            raise ValueError(f"{self.path}: not a results store ({exc})") from None

    def _open_readonly(self) -> None:
        """Connect with ``mode=ro`` and check the format marker (see ``readonly``).

        A store in WAL mode needs its ``-shm`` file to be read; where it is
        missing and cannot be created (a store the user may not write, in a
        folder they may not write) and no ``-wal`` file holds commits, the
        file is read as ``immutable`` (nothing can be writing it: a WAL writer
        keeps its ``-wal`` file).
        """
        if not self.path.exists():
            raise FileNotFoundError(f"{self.path}: no such results store")
        if self.path.is_dir():
            raise ValueError(f"{self.path}: is a directory, not a results store")
        if self.path.stat().st_size == 0:
            raise ValueError(f"{self.path}: not a results store (an empty file)")
        wal = Path(f"{self.path}-wal")
        last: sqlite3.Error | None = None
        for immutable in (False, True):
            if immutable and wal.exists() and wal.stat().st_size > 0:
                break
            uri = (f"file:{urllib.parse.quote(str(self.path.resolve()))}?mode=ro"
                   + ("&immutable=1" if immutable else ""))
            try:
                self._con = sqlite3.connect(uri, uri=True, timeout=30.0, isolation_level=None)
            except sqlite3.Error as exc:
                last = exc
                continue
            try:
                row = self._con.execute("SELECT value FROM meta WHERE key='format'").fetchone()
                self._con.execute("SELECT COUNT(*) FROM runs").fetchone()
            except sqlite3.OperationalError as exc:
                self._con.close()
                if "no such table" in str(exc):
                    raise ValueError(f"{self.path}: not a results store (no {STORE_FORMAT} marker)") from None
                last = exc  # e.g. "unable to open database file": the -shm file
                continue
            except sqlite3.DatabaseError as exc:
                self._con.close()
                raise ValueError(f"{self.path}: not a results store ({exc})") from None
            if row is None or row[0] != STORE_FORMAT:
                self._con.close()
                raise ValueError(f"{self.path}: not a results store (no {STORE_FORMAT} marker)")
            return
        raise ValueError(f"{self.path}: cannot read the results store ({last})")

    def _check_format(self) -> None:
        try:
            row = self._con.execute("SELECT value FROM meta WHERE key='format'").fetchone()
        except sqlite3.DatabaseError:
            row = None
        if row is None or row[0] != STORE_FORMAT:
            self._con.close()
            raise ValueError(f"{self.path}: not a results store (no {STORE_FORMAT} marker)")

    # -- writing ---------------------------------------------------------------

    def add(self, row: Mapping[str, Any]) -> bool:
        """Insert one run row and commit it; ``False`` if its key was already stored."""
        values = _row_values(row)
        cur = self._con.execute(
            f"INSERT OR IGNORE INTO runs ({', '.join(COLUMN_NAMES)}) "
            f"VALUES ({', '.join('?' * len(COLUMN_NAMES))})", values)
        return cur.rowcount == 1

    def add_many(self, rows: Iterable[Mapping[str, Any]]) -> int:
        """Insert rows in one transaction; the number actually inserted."""
        n = 0
        with self._transaction():
            for row in rows:
                n += self.add(row)
        return n

    def add_instance(self, instance_hash: str, doc: Mapping[str, Any] | str) -> bool:
        """Store an instance document once per content hash (the store stays self-contained)."""
        text = doc if isinstance(doc, str) else canonical_json(doc)
        name = None if isinstance(doc, str) else doc.get("name")
        cur = self._con.execute("INSERT OR IGNORE INTO instances (hash, name, doc) VALUES (?, ?, ?)",
                                (instance_hash, name, text))
        return cur.rowcount == 1

    def instance_doc(self, instance_hash: str) -> dict[str, Any] | None:
        """The stored ``creds-instance/1`` document of a content hash, or ``None``."""
        row = self._con.execute("SELECT doc FROM instances WHERE hash=?", (instance_hash,)).fetchone()
        return None if row is None else dict(json.loads(row[0]))

    def delete_failed(self) -> int:
        """Delete the rows of failed runs (``status='error'``) so they can be rerun."""
        cur = self._con.execute("DELETE FROM runs WHERE status='error'")
        return cur.rowcount

    @contextmanager
    def _transaction(self) -> Iterator[None]:
        self._con.execute("BEGIN IMMEDIATE")
        try:
            yield
        except BaseException:
            self._con.execute("ROLLBACK")
            raise
        self._con.execute("COMMIT")

    def set_meta(self, key: str, value: str) -> None:
        """Record a campaign-level fact (e.g. the spread rate of a study) in the ``meta`` table."""
        if key == "format":
            raise ValueError("the format marker cannot be changed")
        self._con.execute("INSERT OR REPLACE INTO meta (key, value) VALUES (?, ?)", (key, str(value)))

    def meta(self) -> dict[str, str]:
        """The ``meta`` table as a dict."""
        return {k: v for k, v in self._con.execute("SELECT key, value FROM meta")}

    # -- reading ---------------------------------------------------------------

    def keys(self) -> set[str]:
        """Keys of every stored run."""
        return {r[0] for r in self._con.execute("SELECT run_key FROM runs")}

    def versions(self) -> dict[str, int]:
        """Number of stored runs per toolkit version (``"unknown"`` for rows without one)."""
        cur = self._con.execute("SELECT COALESCE(toolkit_version, 'unknown'), COUNT(*) FROM runs "
                                "GROUP BY 1 ORDER BY 1")
        return {str(v): int(n) for v, n in cur}

    def keys_carry_version(self) -> bool | None:
        """Whether the stored run keys include the toolkit version (``None``: no run to tell).

        Stores written before the version entered the key hold keys of
        ``(instance, method, kind, params, seed)`` only; resuming one would run
        every run again under a new key. One stored run is re-keyed to tell.
        """
        rec = self._con.execute(
            "SELECT run_key, instance_hash, method, kind, params, seed, toolkit_version FROM runs "
            "WHERE toolkit_version IS NOT NULL ORDER BY id LIMIT 1").fetchone()
        if rec is None:
            return None
        key, h, method, kind, params, seed, version = rec
        return bool(run_key(h, method, kind, json.loads(params), seed, version) == key)

    def errors(self, keys: Iterable[str] | None = None) -> list[tuple[str, str, str]]:
        """``(method, instance_name, error)`` of the failed runs (of ``keys`` if given)."""
        cur = self._con.execute("SELECT run_key, method, COALESCE(instance_name, instance_hash), "
                                "COALESCE(error, '') FROM runs WHERE status='error' ORDER BY id")
        wanted = None if keys is None else set(keys)
        return [(m, n, e) for k, m, n, e in cur if wanted is None or k in wanted]

    def __len__(self) -> int:
        return int(self._con.execute("SELECT COUNT(*) FROM runs").fetchone()[0])

    def rows(self) -> list[dict[str, Any]]:
        """Every stored row as a dict, JSON columns decoded, in insertion order."""
        cur = self._con.execute(f"SELECT {', '.join(COLUMN_NAMES)} FROM runs ORDER BY id")
        out = []
        for rec in cur:
            d = dict(zip(COLUMN_NAMES, rec, strict=True))
            for c in JSON_COLUMNS:
                if d[c] is not None:
                    d[c] = json.loads(d[c])
            out.append(d)
        return out

    def dataframe(self, *, decode_json: bool = False) -> pd.DataFrame:
        """All runs as a DataFrame (one row per run, columns of :data:`COLUMNS`).

        JSON columns stay text unless ``decode_json``; ``success`` and
        ``converged`` are nullable booleans.
        """
        df = pd.read_sql_query(f"SELECT {', '.join(COLUMN_NAMES)} FROM runs ORDER BY id", self._con)
        for c in ("success", "converged"):
            df[c] = df[c].astype("boolean")
        if decode_json:
            for c in JSON_COLUMNS:
                df[c] = df[c].map(lambda s: json.loads(s) if isinstance(s, str) else None)
        return df

    def export(self, path: str | os.PathLike[str]) -> Path:
        """Write all runs to ``.parquet`` or ``.csv`` (by extension); returns the path."""
        p = Path(path)
        df = self.dataframe()
        if p.suffix == ".parquet":
            df.to_parquet(p, index=False)
        elif p.suffix == ".csv":
            df.to_csv(p, index=False)
        else:
            raise ValueError(f"{p}: export format must be .parquet or .csv")
        return p

    def close(self) -> None:
        """Close the connection."""
        self._con.close()

    def __enter__(self) -> ResultsStore:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def rows_frame(rows: Iterable[Mapping[str, Any]]) -> pd.DataFrame:
    """Rows not (yet) stored as a DataFrame shaped like :meth:`ResultsStore.dataframe`."""
    df = pd.DataFrame([dict(r) for r in rows]).reindex(columns=list(COLUMN_NAMES))
    for c in ("success", "converged"):
        df[c] = df[c].astype("boolean")
    return df


def _row_values(row: Mapping[str, Any]) -> list[Any]:
    missing = [c for c in ("run_key", "instance_hash", "method", "kind", "params", "seed", "status")
               if row.get(c) is None]
    if missing:
        raise ValueError(f"run row lacks {', '.join(missing)}")
    out: list[Any] = []
    for c in COLUMN_NAMES:
        v = row.get(c)
        if c in JSON_COLUMNS and v is not None and not isinstance(v, str):
            v = canonical_json(v)
        elif isinstance(v, bool):
            v = int(v)
        elif isinstance(v, float) and not math.isfinite(v):
            v = None
        elif v is not None and hasattr(v, "item"):  # numpy scalar
            v = v.item()
            if isinstance(v, float) and not math.isfinite(v):
                v = None
        out.append(v)
    return out
