"""A solver's variable values of an exported ``milp`` model, read back into a plan.

Three formats of values, one ``name value`` pair per variable:

``sol``
    The common text format: a line ``NAME VALUE`` per variable, as Gurobi,
    SCIP and others write it (anything after the value, such as SCIP's
    ``(obj:...)``, is ignored); lines starting with ``#`` are comments, and
    header lines with a ``:`` or ``=`` before the value (SCIP's ``objective
    value: ...``) are skipped.
``highs``
    HiGHS's own solution file, as ``Highs.writeSolution(path, 0)`` (raw, the
    style HiGHS writes by default) or ``Highs.writeSolution(path, 4)`` (sparse)
    writes it: the values under ``# Columns``.
``csv``
    Two columns ``name,value``, with or without that header row.

A variable left out is 0 (SCIP writes only the non-zero ones). The names are
those of :func:`exact.milp_export.column_names`, rebuilt from the instance:
a name that is not one of them, a binary that is not 0 or 1, a row of the
model the values violate (its rows and first tangent cuts, which every
exported file holds), or arcs and assignments that do not make routes, mean
that the values are not a solution of the model exported for that instance
(made for another instance with the same ids, say), and are refused with one
line (:class:`ValuesError`). The routes are rebuilt from the arcs
(``first_U_F``, ``next_U_F_G``) exactly as ``milp`` does
(:meth:`exact.milp_model.Model.extract`).
"""

from __future__ import annotations

import csv
import math
import os
from collections.abc import Mapping
from pathlib import Path

import numpy as np
import numpy.typing as npt
import scipy.sparse as sp

from instances import Instance, Plan
from instances.errors import InputError, SolutionError

from .milp_export import column_names, model_for
from .milp_model import Model

#: The value formats :func:`read_values` reads.
VALUE_FORMATS = ("sol", "highs", "csv")
#: How far from 0 or 1 a binary's value may be (solvers' integrality tolerances are 1e-5 to 1e-9).
INTEGRALITY = 1e-4
#: How far values may violate a row, relative to 1 + the sum of the row's absolute terms (a
#: solver's feasibility tolerance, values written with fewer digits).
ROW_TOLERANCE = 1e-5


class ValuesError(InputError):
    """A values file that does not parse, or does not match the exported model."""


def detect_format(path: str | os.PathLike[str], text: str) -> str:
    """The format of a values file: ``csv`` by its suffix, ``highs`` by its first line, else ``sol``."""
    if Path(path).suffix.lower() == ".csv":
        return "csv"
    first = next((line.strip() for line in text.splitlines() if line.strip()), "")
    return "highs" if first == "Model status" else "sol"


def _number(text: str, where: str, source: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise ValuesError(f"{text[:40]!r} is not a number", source=source, field=where) from None
    if not math.isfinite(v):
        raise ValuesError(f"must be finite, got {text[:40]!r}", source=source, field=where)
    return v


def _put(out: dict[str, float], name: str, value: float, where: str, source: str) -> None:
    if name in out:
        raise ValuesError(f"variable {name!r} is given twice", source=source, field=where)
    out[name] = value


def _parse_sol(text: str, source: str) -> dict[str, float]:
    out: dict[str, float] = {}
    for n, raw in enumerate(text.splitlines(), 1):
        line = raw.strip()
        if not line or line.startswith("#"):
            continue
        tokens = line.split()
        if len(tokens) < 2 or any(c in " ".join(tokens[:2]) for c in ":="):
            continue  # a header line: "objective value: 12.5", "Objective = 3"
        _put(out, tokens[0], _number(tokens[1], f"line {n}", source), f"line {n}", source)
    return out


def _parse_highs(text: str, source: str) -> dict[str, float]:
    lines = text.splitlines()
    for k, line in enumerate(lines):
        if line.strip() == "# Primal solution values":
            nxt = lines[k + 1].strip() if k + 1 < len(lines) else ""
            if nxt not in ("Feasible", "Infeasible"):
                status = lines[1].strip() if len(lines) > 1 else "unknown"
                raise ValuesError(f"holds no primal solution (model status: {status})",
                                  source=source)
    start = next((k for k, line in enumerate(lines) if line.startswith("# Columns")), None)
    if start is None:
        raise ValuesError("no '# Columns' section: not a HiGHS solution file in the raw or "
                          "sparse style (Highs.writeSolution(path, 0))", source=source)
    sparse = "sparse" in lines[start]
    out: dict[str, float] = {}
    for n in range(start + 1, len(lines)):
        line = lines[n].strip()
        if line.startswith("#"):
            break
        if not line:
            continue
        tokens = line.split()
        if len(tokens) != (3 if sparse else 2):
            raise ValuesError(f"expected 'name value{' index' if sparse else ''}', got "
                              f"{line[:60]!r}", source=source, field=f"line {n + 1}")
        _put(out, tokens[0], _number(tokens[1], f"line {n + 1}", source), f"line {n + 1}",
             source)
    return out


def _parse_csv(text: str, source: str) -> dict[str, float]:
    out: dict[str, float] = {}
    rows = csv.reader(text.splitlines())
    for n, row in enumerate(rows, 1):
        cells = [c.strip() for c in row]
        if not any(cells):
            continue
        if n == 1 and [c.lower() for c in cells] == ["name", "value"]:
            continue
        if len(cells) != 2:
            raise ValuesError(f"expected two cells (name,value), got {len(cells)}",
                              source=source, field=f"line {n}")
        _put(out, cells[0], _number(cells[1], f"line {n}", source), f"line {n}", source)
    return out


def read_values(path: str | os.PathLike[str], fmt: str | None = None) -> tuple[dict[str, float], str]:
    """The variable values of a solver's file, and the format read.

    Parameters
    ----------
    path
        The file.
    fmt
        One of :data:`VALUE_FORMATS`, or ``None`` to tell by :func:`detect_format`.

    Raises
    ------
    ValuesError
        The file cannot be read or does not parse (one line naming it and the line).
    """
    source = str(path)
    try:
        text = Path(path).read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ValuesError("no such file", source=source) from None
    except IsADirectoryError:
        raise ValuesError("is a directory, not a file", source=source) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ValuesError(f"cannot read: {exc}", source=source) from None
    fmt = fmt or detect_format(path, text)
    if fmt not in VALUE_FORMATS:
        raise ValueError(f"unknown values format {fmt!r}; one of {', '.join(VALUE_FORMATS)}")
    parse = {"sol": _parse_sol, "highs": _parse_highs, "csv": _parse_csv}[fmt]
    return parse(text, source), fmt


def _check_rows(model: Model, x: npt.NDArray[np.float64], what: str, source: str | None) -> None:
    """Refuse values that violate a row of the model (its rows and first tangents, which every
    exported file holds whatever its cut loop added), beyond :data:`ROW_TOLERANCE`."""
    nb, nc = model.nb, model.nc
    Ab, Ac, hi = model.static.matrices(nb, nc)
    Cb, Cc, chi = model.cut_rows().matrices(nb, nc)
    A = sp.vstack([sp.hstack([Ab, Ac]), sp.hstack([Cb, Cc])], format="csr")
    h = np.concatenate([hi, chi])
    excess = A @ x - h
    scale = 1.0 + abs(A) @ np.abs(x) + np.abs(h)
    bad = np.nonzero(excess > ROW_TOLERANCE * scale)[0]
    if bad.size:
        k = int(bad[0])
        row = f"row{k}" if k < Ab.shape[0] else "a tangent cut"
        raise ValuesError(f"the values violate {row} by {float(excess[k]):.3g}: they are not a "
                          f"solution of {what}", source=source)


def plan_from_values(instance: Instance, values: Mapping[str, float], *,
                     source: str | None = None) -> Plan:
    """The plan of a solution of the model :mod:`exact.milp_export` writes for ``instance``.

    Raises
    ------
    ValuesError
        A name the model does not have, a binary that is not 0 or 1, no value
        of any variable, or arcs and assignments that do not make one route
        per UAV through its assigned fires.
    """
    model = model_for(instance)
    names = column_names(model)
    index = {name: k for k, name in enumerate(names)}
    unknown = [name for name in values if name not in index]
    what = f"the model creds export writes for instance {instance.name!r}"
    if unknown:
        more = f" (and {len(unknown) - 1} more)" if len(unknown) > 1 else ""
        raise ValuesError(f"variable {unknown[0]!r}{more} is not a variable of {what}",
                          source=source)
    if model.nb and not values:
        raise ValuesError(f"holds no value of a variable of {what}", source=source)
    x = np.zeros(model.nb + model.nc)
    for name, v in values.items():
        k = index[name]
        if k < model.nb and min(abs(v), abs(v - 1.0)) > INTEGRALITY:
            raise ValuesError(f"{name} = {v!r}: a binary must be 0 or 1", source=source)
        x[k] = v
    _check_rows(model, x, what, source)
    routes = model.extract(np.round(x[:model.nb]))
    prep = model.prep
    assigned = {p for p, k in model.y.items() if x[k] > 0.5}
    routed = {(i, j) for i, r in enumerate(routes) for j in r}
    if assigned != routed:
        i, j = sorted(assigned ^ routed)[0]
        side = "assigned but not on the route" if (i, j) in assigned else "on the route but not assigned"
        raise ValuesError(f"fire {instance.fire_ids[prep.free[j]]!r} is {side} of UAV "
                          f"{instance.uav_ids[i]!r}: the values are not a solution of {what}",
                          source=source)
    plan = prep.to_plan(routes)
    try:
        plan.validate(instance)
    except SolutionError as exc:
        raise ValuesError(f"{exc.message}: the values are not a solution of {what}",
                          source=source) from None
    return plan
