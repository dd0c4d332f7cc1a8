"""Reading and writing ``creds-instance/1`` and ``creds-solution/1`` files."""

from __future__ import annotations

import contextlib
import json
import math
import os
import secrets
import sys
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import IO, TYPE_CHECKING, Any

from . import objectives
from .errors import InstanceError, SolutionError
from .instance import Instance
from .plan import Plan
from .result import SOLUTION_FORMAT, Result, Status, json_safe

if TYPE_CHECKING:
    from .evaluate import Evaluation

PathLike = str | os.PathLike[str]


class _DuplicateKey(ValueError):
    pass


def _no_duplicate_keys(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for key, val in pairs:
        if key in out:
            raise _DuplicateKey(key)
        out[key] = val
    return out


def _load_json(path: PathLike, error: type[InstanceError] | type[SolutionError]) -> Any:
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise error("no such file", source=str(p)) from None
    except IsADirectoryError:
        raise error("is a directory, not a file", source=str(p)) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise error(f"cannot read: {exc}", source=str(p)) from None
    return _parse_json(text, str(p), error)


class _NotJson(ValueError):
    pass


def _no_constants(name: str) -> Any:
    raise _NotJson(name)


def _parse_json(text: str, source: str, error: type[InstanceError] | type[SolutionError]) -> Any:
    constants = _no_constants if error is SolutionError else None
    try:
        return json.loads(text, object_pairs_hook=_no_duplicate_keys, parse_constant=constants)
    except _DuplicateKey as exc:
        raise error(f"malformed JSON: duplicate key {exc.args[0]!r}", source=source) from None
    except _NotJson as exc:
        raise error(f"malformed JSON: {exc.args[0]} is not a JSON number (a figure that is not "
                    "finite is written null)", source=source) from None
    except json.JSONDecodeError as exc:
        raise error(f"malformed JSON at line {exc.lineno} column {exc.colno}: {exc.msg}",
                    source=source) from None
    except RecursionError:
        raise error("malformed JSON: nested too deeply", source=source) from None


def read_instance(path: PathLike) -> Instance:
    """Load and validate an instance file.

    Raises
    ------
    InstanceError
        One-line message naming the file and the field.
    """
    doc = _load_json(path, InstanceError)
    return Instance.from_dict(doc, source=str(path))


def read_instance_stream(stream: IO[str] | None = None, *, source: str = "<stdin>") -> Instance:
    """Load and validate an instance from a text stream (standard input by default)."""
    stream = sys.stdin if stream is None else stream
    try:
        text = stream.read()
    except (OSError, UnicodeDecodeError) as exc:
        raise InstanceError(f"cannot read: {exc}", source=source) from None
    if not text.strip():
        raise InstanceError("empty input (expected a creds-instance/1 document)", source=source)
    return Instance.from_dict(_parse_json(text, source, InstanceError), source=source)


@contextlib.contextmanager
def atomic_path(path: PathLike) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; on success it is renamed to ``path``.

    Whatever is written to the temporary path only appears under ``path``
    once complete: if the body raises (or is interrupted by Ctrl-C), the
    temporary file is removed and ``path`` is left as it was. The parent folder
    is created if missing.
    """
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    # same suffix, so that writers choosing the format by extension (matplotlib) still can;
    # created by the writer, so with the usual permissions
    tmp_path = p.with_name(f".{p.stem}.{os.getpid()}.{secrets.token_hex(4)}.tmp{p.suffix}")
    try:
        yield tmp_path
        os.replace(tmp_path, p)
    except OSError as exc:
        with contextlib.suppress(OSError):
            tmp_path.unlink()
        if exc.filename is not None and str(exc.filename) == str(tmp_path):
            # say which file was asked for, not the temporary name beside it
            raise type(exc)(exc.errno, exc.strerror, str(p)) from None
        raise
    except BaseException:
        with contextlib.suppress(OSError):
            tmp_path.unlink()
        raise


def atomic_write_text(path: PathLike, text: str) -> Path:
    """Write ``text`` to ``path`` through a temporary file and a rename (:func:`atomic_path`)."""
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return Path(path)


def write_instance(instance: Instance, path: PathLike) -> Path:
    """Write ``instance`` as canonical JSON; the same instance gives the same bytes.

    The file appears complete or not at all (written to a temporary name, then renamed).
    """
    return atomic_write_text(path, instance.to_json())


def solution_from_dict(doc: Any, instance: Instance, *, source: str | None = None,
                       bind: bool = True) -> tuple[Plan, dict[str, Any]]:
    """Validate a ``creds-solution/1`` document against ``instance``.

    Returns the plan and the document. Raises :class:`SolutionError`.

    With ``bind`` (the default) the document must have been made for
    ``instance``: its ``instance_hash``, when present, must be the instance's
    content hash. A document without one (hand-written, or from before the
    hash was written) is accepted only if the ``instance`` name it gives, if
    any, is the instance's name; its ids are then checked like any other
    (:func:`binding_note` says so in one line).
    """
    try:
        if not isinstance(doc, dict):
            raise SolutionError("top level must be a JSON object")
        fmt = doc.get("format")
        if fmt is None:
            raise SolutionError("missing", field="format")
        if fmt != SOLUTION_FORMAT:
            raise SolutionError(
                f"unknown format {fmt!r} (this toolkit reads {SOLUTION_FORMAT!r})", field="format"
            )
        if "routes" not in doc:
            raise SolutionError("missing", field="routes")
        check_solution_fields(doc)
        if bind:
            _check_binding(doc, instance)
        plan = Plan.from_ids(instance, doc["routes"])
    except SolutionError as err:
        raise (err.with_source(source) if source else err) from None
    return plan, doc


_HASH_CHARS = frozenset("0123456789abcdef")
_STATUSES = ("optimal", "feasible", "infeasible", "time_limit", "error")
_OTHER_FIGURES = ("quench_time", "fer")


def _is_number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _is_integer(v: Any) -> bool:
    # JSON Schema's "integer": a number with no fractional part (3.0 included)
    return _is_number(v) and float(v).is_integer()


def _kind(v: Any) -> str:
    return json.dumps(v)[:40] if v is None or isinstance(v, (bool, int, float, str)) \
        else type(v).__name__.replace("dict", "object").replace("list", "array")


def _figure(v: Any, where: str) -> None:
    if v is not None and not _is_number(v):
        raise SolutionError(f"must be a number or null, got {_kind(v)}", field=where)


def _count(v: Any, where: str) -> None:
    if not _is_integer(v) or v < 0:
        raise SolutionError(f"must be a non-negative integer, got {_kind(v)}", field=where)


def _typed(doc: Mapping[str, Any], key: str, typ: type, what: str) -> Any:
    v = doc.get(key)
    if key in doc and not isinstance(v, typ):
        raise SolutionError(f"must be {what}, got {_kind(v)}", field=key)
    return v


def check_solution_fields(doc: Mapping[str, Any]) -> None:
    """Check every field of a ``creds-solution/1`` document as its JSON Schema does.

    ``instances/schemas/creds-solution-1.schema.json`` and this function accept
    and refuse the same documents (a test holds them to it): types, the
    ``status`` and ``objective_name`` values, the figures (numbers or ``null``),
    counts (non-negative integers), ``bound`` (``null`` or an object with
    ``mitigated``), ``runtime_s`` (a number >= 0), the hash's form, the
    per-fire rows. The routes are checked by :meth:`Plan.from_ids` (against the
    instance). Raises :class:`SolutionError` naming the field.
    """
    for key in ("instance", "method", "toolkit_version"):
        _typed(doc, key, str, "a string")
    h = _typed(doc, "instance_hash", str, "a string")
    if isinstance(h, str) and (len(h) != 64 or not set(h) <= _HASH_CHARS):
        raise SolutionError("must be 64 lower-case hexadecimal digits (a SHA-256)",
                            field="instance_hash")
    for key, values in (("status", _STATUSES), ("objective_name", objectives.names())):
        if key in doc and doc[key] not in values:
            raise SolutionError(f"unknown {key.replace('_', ' ')} {_kind(doc[key])}; one of "
                                f"{', '.join(values)}", field=key)
    objective = _typed(doc, "objective", dict, "an object of figures")
    if objective is not None:
        if "mitigated" in objective:
            _count(objective["mitigated"], "objective.mitigated")
        if "success" in objective and not isinstance(objective["success"], bool):
            raise SolutionError(f"must be true or false, got {_kind(objective['success'])}",
                                field="objective.success")
        for key, v in objective.items():
            if key in objectives.names() or key in _OTHER_FIGURES:
                _figure(v, f"objective.{key}")
            elif key not in ("mitigated", "success"):
                raise SolutionError(f"unknown figure; known: mitigated, success, "
                                    f"{', '.join(objectives.names() + _OTHER_FIGURES)}", field=f"objective.{key}")
    if "bound" in doc and doc["bound"] is not None:
        bound = _typed(doc, "bound", dict, "null or an object")
        if "mitigated" not in bound:
            raise SolutionError("missing", field="bound.mitigated")
        for key in ("mitigated", "min_count"):
            if key in bound:
                _count(bound[key], f"bound.{key}")
        for key in objectives.names():
            if key in bound:
                _figure(bound[key], f"bound.{key}")
        if "count_proven" in bound and not isinstance(bound["count_proven"], bool):
            raise SolutionError(f"must be true or false, got {_kind(bound['count_proven'])}",
                                field="bound.count_proven")
    if "runtime_s" in doc:
        v = doc["runtime_s"]
        if not _is_number(v) or v < 0:
            raise SolutionError(f"must be a number of seconds >= 0, got {_kind(v)}",
                                field="runtime_s")
    _typed(doc, "info", dict, "an object")
    fires = _typed(doc, "fires", list, "an array of per-fire rows")
    for k, row in enumerate(fires or ()):
        where = f"fires[{k}]"
        if not isinstance(row, dict):
            raise SolutionError(f"must be an object, got {_kind(row)}", field=where)
        if not isinstance(row.get("id"), str):
            raise SolutionError("must be a string" if "id" in row else "missing",
                                field=f"{where}.id")
        if "uav" in row and row["uav"] is not None and not isinstance(row["uav"], str):
            raise SolutionError(f"must be a string or null, got {_kind(row['uav'])}",
                                field=f"{where}.uav")
        for key in ("start", "completion", "area_start", "quench_time"):
            if key in row:
                _figure(row[key], f"{where}.{key}")
        for key in ("missed", "done"):
            if key in row and not isinstance(row[key], bool):
                raise SolutionError(f"must be true or false, got {_kind(row[key])}",
                                    field=f"{where}.{key}")


def _check_binding(doc: Mapping[str, Any], instance: Instance) -> None:
    claimed = doc.get("instance_hash")
    if claimed is not None:
        if not isinstance(claimed, str):
            raise SolutionError(f"must be a string, got {claimed!r}", field="instance_hash")
        if claimed != instance.content_hash:
            named = doc.get("instance")
            of = f" ({named!r})" if isinstance(named, str) else ""
            raise SolutionError(
                f"made for another instance{of}: hash {claimed[:12]}... is not "
                f"{instance.name!r}'s {instance.content_hash[:12]}...", field="instance_hash")
        return
    named = doc.get("instance")
    if named is not None and named != instance.name:
        raise SolutionError(f"made for instance {named!r}, not {instance.name!r} (and it carries "
                            "no instance_hash to tell otherwise)", field="instance")


def binding_note(doc: Mapping[str, Any], instance: Instance) -> str | None:
    """One line when ``doc`` carries no ``instance_hash`` (only its ids could be checked)."""
    if doc.get("instance_hash") is not None:
        return None
    return (f"carries no instance_hash; its ids match {instance.name!r}, but it cannot be "
            "proven to have been made for it")


def read_solution(path: PathLike, instance: Instance, *, bind: bool = True) -> tuple[Plan, dict[str, Any]]:
    """Load a solution file and check it against ``instance`` (see :func:`solution_from_dict`)."""
    doc = _load_json(path, SolutionError)
    return solution_from_dict(doc, instance, source=str(path), bind=bind)


def check_claims(doc: Mapping[str, Any], evaluation: Evaluation, *, source: str | None = None,
                 rel_tol: float = 1e-6, abs_tol: float = 1e-6) -> None:
    """Refuse a solution whose ``status`` is unknown or whose ``objective`` contradicts the evaluator.

    ``status``, when present, must be one of :class:`~instances.result.Status`;
    each figure claimed under ``objective`` must equal the shared evaluator's
    re-scoring of the routes (to ``rel_tol``/``abs_tol``, or to the precision
    the claim is written with: ``5234.1`` claims the figure rounded to one
    decimal, see :func:`printed_precision`; counts exactly; ``null`` claims a
    figure that is not finite). Raises :class:`SolutionError` naming the field.
    """
    try:
        status = doc.get("status")
        if status is not None and status not in {s.value for s in Status}:
            raise SolutionError(f"unknown status {status!r}; one of "
                                f"{', '.join(s.value for s in Status)}", field="status")
        claimed = doc.get("objective")
        if claimed is None:
            return
        if not isinstance(claimed, Mapping):
            raise SolutionError("must be an object of figures", field="objective")
        figures = evaluation.figures()
        for key, value in claimed.items():
            if key not in figures:
                raise SolutionError(f"unknown figure; known: {', '.join(figures)}",
                                    field=f"objective.{key}")
            ours = figures[key]
            if _same(value, ours, rel_tol, abs_tol):
                continue
            raise SolutionError(f"claimed {value!r}, but the evaluator gives {ours!r} for these "
                                "routes", field=f"objective.{key}")
    except SolutionError as err:
        raise (err.with_source(source) if source else err) from None


def _same(claimed: Any, ours: Any, rel_tol: float, abs_tol: float) -> bool:
    if isinstance(ours, bool) or isinstance(claimed, bool):
        return isinstance(claimed, bool) and isinstance(ours, bool) and claimed == ours
    if claimed is None:
        return ours is None or (isinstance(ours, float) and not math.isfinite(ours))
    if not isinstance(claimed, (int, float)) or not isinstance(ours, (int, float)):
        return False
    if not math.isfinite(float(ours)) or not math.isfinite(float(claimed)):
        return False
    if isinstance(ours, int):  # a count: exactly
        return float(claimed) == float(ours)
    if math.isclose(float(claimed), float(ours), rel_tol=rel_tol, abs_tol=abs_tol):
        return True
    # a figure rounded for print (the README's "area": 5234.1): equal to ours rounded to the
    # digits written, i.e. within half a unit of its last digit
    return abs(float(claimed) - float(ours)) <= printed_precision(claimed) * (1 + 1e-9)


def printed_precision(value: float) -> float:
    """Half a unit of the last digit of ``value`` as written (shortest repr): 0.05 for 5234.1.

    ``812`` and ``812.0`` give 0.5 and 0.05, ``1.5e-07`` gives 5e-09.
    """
    text = repr(value) if isinstance(value, float) else str(int(value))
    mantissa, _, exp = text.lower().partition("e")
    decimals = len(mantissa.partition(".")[2]) - (int(exp) if exp else 0)
    return 0.5 * 10.0 ** (-decimals)


def solution_json(result: Result, instance: Instance, *, schedule: bool = False) -> str:
    """The ``creds-solution/1`` text of ``result``: strict JSON (no NaN or Infinity)."""
    doc = json_safe(result.to_solution(instance, schedule=schedule))
    return json.dumps(doc, indent=1, allow_nan=False) + "\n"


def write_solution(result: Result, instance: Instance, path: PathLike, *, schedule: bool = False) -> Path:
    """Write ``result`` as a ``creds-solution/1`` file (strict JSON, written atomically)."""
    return atomic_write_text(path, solution_json(result, instance, schedule=schedule))
