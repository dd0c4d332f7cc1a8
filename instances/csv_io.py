"""An instance (``creds-instance/1``) and a solution's routes as CSV tables, and back.

An instance is a folder of three files, one column per field of the JSON
document, with the same names:

``instance.csv``
    one row: ``format``, ``name``, ``width``, ``height`` (the area) and ``meta``
    (the free provenance object as JSON text, empty when there is none);
``uavs.csv``
    one row per UAV: ``id``, ``x``, ``y``, ``speed``, ``quench_rate``, ``sensing_radius``;
``fires.csv``
    one row per fire: ``id``, ``x``, ``y``, ``radius``, ``spread_rate``, ``ignition_time``.

Numbers are written as the JSON writer writes them (integral values as
integers, others as the shortest text that reads back to the same float), so
:func:`read_instance_csv` gives back an equal instance whose JSON is the same
bytes. The reader checks what the JSON reader checks (every field, through
:meth:`Instance.from_dict`), and a cell that is not a number in one line naming
the file, the line and the column.

A solution's routes are ``routes.csv``: one row per routed fire, ``uav``,
``position`` (1 for the first fire of the route) and ``fire``.
"""

from __future__ import annotations

import csv
import io
import json
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from .errors import InstanceError, SolutionError
from .instance import INSTANCE_FORMAT, Instance, _num
from .io import atomic_write_text

PathLike = str | os.PathLike[str]

INSTANCE_FILE = "instance.csv"
UAVS_FILE = "uavs.csv"
FIRES_FILE = "fires.csv"
ROUTES_FILE = "routes.csv"
#: The files of an instance folder, in the order they are written.
INSTANCE_FILES = (INSTANCE_FILE, UAVS_FILE, FIRES_FILE)

INSTANCE_COLUMNS = ("format", "name", "width", "height", "meta")
UAV_COLUMNS = ("id", "x", "y", "speed", "quench_rate", "sensing_radius")
FIRE_COLUMNS = ("id", "x", "y", "radius", "spread_rate", "ignition_time")
ROUTE_COLUMNS = ("uav", "position", "fire")


def _cell(value: Any) -> str:
    """A number as the JSON writer writes it; a string as it is."""
    if isinstance(value, str):
        return value
    return repr(_num(float(value)))


def _table(columns: Sequence[str], rows: Sequence[Sequence[Any]]) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(columns)
    for row in rows:
        w.writerow([_cell(v) for v in row])
    return buf.getvalue()


def instance_tables(instance: Instance) -> dict[str, str]:
    """The CSV text of each file of ``instance``'s folder, by file name."""
    doc = instance.to_dict()
    meta = json.dumps(doc["meta"], allow_nan=False) if "meta" in doc else ""
    return {
        INSTANCE_FILE: _table(INSTANCE_COLUMNS, [[doc["format"], doc["name"],
                                                 doc["area"]["width"], doc["area"]["height"],
                                                 meta]]),
        UAVS_FILE: _table(UAV_COLUMNS, [[u[c] for c in UAV_COLUMNS] for u in doc["uavs"]]),
        FIRES_FILE: _table(FIRE_COLUMNS, [[f[c] for c in FIRE_COLUMNS] for f in doc["fires"]]),
    }


def write_instance_csv(instance: Instance, folder: PathLike) -> list[Path]:
    """Write ``instance`` as :data:`INSTANCE_FILES` into ``folder`` (created); the files written."""
    out = []
    for name, text in instance_tables(instance).items():
        out.append(atomic_write_text(Path(folder) / name, text))
    return out


def _rows(path: Path, columns: Sequence[str],
          optional: Sequence[str] = ()) -> list[tuple[int, dict[str, str]]]:
    """The rows of a CSV file with a header, each with its line number; a missing or unknown
    column, or a row of another length, refused."""
    source = str(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InstanceError("no such file", source=source) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InstanceError(f"cannot read: {exc}", source=source) from None
    reader = csv.reader(io.StringIO(text, newline=""))
    try:
        header = next(reader)
    except StopIteration:
        raise InstanceError(f"empty (expected the header {','.join(columns)})",
                            source=source) from None
    except csv.Error as exc:
        raise InstanceError(f"malformed CSV: {exc}", source=source) from None
    unknown = [c for c in header if c not in columns]
    if unknown:
        raise InstanceError(f"unknown column {unknown[0]!r} (expected {', '.join(columns)})",
                            source=source, field="line 1")
    missing = [c for c in columns if c not in header and c not in optional]
    if missing:
        raise InstanceError(f"missing column {missing[0]!r}", source=source, field="line 1")
    if len(set(header)) != len(header):
        raise InstanceError("a column appears twice", source=source, field="line 1")
    out = []
    try:
        for row in reader:
            if not any(c.strip() for c in row):
                continue
            if len(row) != len(header):
                raise InstanceError(f"{len(row)} cells for {len(header)} columns", source=source,
                                    field=f"line {reader.line_num}")
            out.append((reader.line_num, dict(zip(header, row, strict=True))))
    except csv.Error as exc:
        raise InstanceError(f"malformed CSV: {exc}", source=source) from None
    return out


def _number(row: Mapping[str, str], key: str, source: Path, line: int) -> float:
    text = row[key].strip()
    try:
        return float(text)
    except ValueError:
        raise InstanceError(f"must be a number, got {text[:40]!r}", source=str(source),
                            field=f"line {line}, column {key}") from None


def _records(path: Path, columns: Sequence[str], optional: Sequence[str] = ()) -> list[dict[str, Any]]:
    """Rows as JSON-like records: ``id`` a string, every other cell a number (an empty optional
    cell left out, so that its default applies)."""
    out = []
    for line, row in _rows(path, columns, optional):
        rec: dict[str, Any] = {}
        for key in columns:
            if key not in row:
                continue
            if key == "id":
                rec[key] = row[key]
            elif key in optional and not row[key].strip():
                continue
            else:
                rec[key] = _number(row, key, path, line)
        out.append(rec)
    return out


def read_instance_csv(folder: PathLike) -> Instance:
    """Read an instance folder written by :func:`write_instance_csv` (or by hand).

    Raises
    ------
    InstanceError
        A missing file or column, a cell that is not a number, or any field the
        JSON reader refuses; one line naming the file.
    """
    root = Path(folder)
    if not root.is_dir():
        raise InstanceError("not a folder of instance CSV files"
                            if root.exists() else "no such folder", source=str(root))
    top = _rows(root / INSTANCE_FILE, INSTANCE_COLUMNS, optional=("meta",))
    if len(top) != 1:
        raise InstanceError(f"must hold exactly one row, holds {len(top)}",
                            source=str(root / INSTANCE_FILE))
    line, head = top[0]
    doc: dict[str, Any] = {
        "format": head["format"], "name": head["name"],
        "area": {"width": _number(head, "width", root / INSTANCE_FILE, line),
                 "height": _number(head, "height", root / INSTANCE_FILE, line)},
        "uavs": _records(root / UAVS_FILE, UAV_COLUMNS),
        "fires": _records(root / FIRES_FILE, FIRE_COLUMNS, optional=("ignition_time",)),
    }
    meta = head.get("meta", "").strip()
    if meta:
        try:
            doc["meta"] = json.loads(meta)
        except ValueError as exc:
            raise InstanceError(f"meta is not JSON: {exc}", source=str(root / INSTANCE_FILE),
                                field=f"line {line}, column meta") from None
    if doc["format"] != INSTANCE_FORMAT:
        raise InstanceError(f"unknown format {doc['format']!r} (this toolkit reads "
                            f"{INSTANCE_FORMAT!r})", source=str(root / INSTANCE_FILE),
                            field=f"line {line}, column format")
    return Instance.from_dict(doc, source=str(root))


def check_routes(routes: Any) -> dict[str, list[str]]:
    """``routes`` of a ``creds-solution/1`` document, checked for shape: ``{uav: [fire, ...]}``.

    Raises
    ------
    SolutionError
        Not an object of lists of ids, or a fire in two places.
    """
    if not isinstance(routes, Mapping):
        raise SolutionError("must be an object mapping UAV ids to lists of fire ids",
                            field="routes")
    seen: dict[str, str] = {}
    out: dict[str, list[str]] = {}
    for uav, fires in routes.items():
        if not isinstance(fires, list) or not all(isinstance(f, str) for f in fires):
            raise SolutionError("must be a list of fire ids", field=f"routes.{uav}")
        for f in fires:
            if f in seen:
                raise SolutionError(f"fire {f!r} appears twice (routes of {seen[f]!r} and "
                                    f"{uav!r})", field="routes")
            seen[f] = uav
        out[str(uav)] = list(fires)
    return out


def routes_table(routes: Mapping[str, Sequence[str]]) -> str:
    """The ``routes.csv`` text of ``{uav: [fire, ...]}`` (UAVs in the given order)."""
    rows = [[uav, str(k), fire] for uav, fires in check_routes(routes).items()
            for k, fire in enumerate(fires, 1)]
    return _table(ROUTE_COLUMNS, rows)


def write_routes_csv(routes: Mapping[str, Sequence[str]], folder: PathLike) -> Path:
    """Write :data:`ROUTES_FILE` into ``folder``; its path."""
    return atomic_write_text(Path(folder) / ROUTES_FILE, routes_table(routes))


def read_routes_csv(path: PathLike) -> dict[str, list[str]]:
    """``{uav: [fire, ...]}`` of a ``routes.csv`` (positions 1, 2, ... per UAV, in any row order).

    Raises
    ------
    SolutionError
        A missing column, or positions that are not 1 to the route's length.
    """
    p = Path(path)
    try:
        rows = _rows(p, ROUTE_COLUMNS)
    except InstanceError as exc:
        raise SolutionError(exc.message, source=exc.source, field=exc.field) from None
    by_uav: dict[str, dict[int, str]] = {}
    for line, row in rows:
        where = f"line {line}, column position"
        try:
            pos = int(row["position"])
        except ValueError:
            raise SolutionError(f"must be an integer, got {row['position'][:40]!r}",
                                source=str(p), field=where) from None
        slots = by_uav.setdefault(row["uav"], {})
        if pos in slots:
            raise SolutionError(f"UAV {row['uav']!r} has two fires at position {pos}",
                                source=str(p), field=where)
        slots[pos] = row["fire"]
    out = {}
    for uav, slots in by_uav.items():
        if sorted(slots) != list(range(1, len(slots) + 1)):
            raise SolutionError(f"the positions of UAV {uav!r} must be 1 to {len(slots)}",
                                source=str(p))
        out[uav] = [slots[k] for k in sorted(slots)]
    return check_routes(out)
