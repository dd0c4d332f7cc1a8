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


def _parse_json(text: str, source: str, error: type[InstanceError] | type[SolutionError]) -> Any:
    try:
        return json.loads(text, object_pairs_hook=_no_duplicate_keys)
    except _DuplicateKey as exc:
        raise error(f"malformed JSON: duplicate key {exc.args[0]!r}", source=source) from None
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
        if bind:
            _check_binding(doc, instance)
        plan = Plan.from_ids(instance, doc["routes"])
    except SolutionError as err:
        raise (err.with_source(source) if source else err) from None
    return plan, doc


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
    re-scoring of the routes (to ``rel_tol``/``abs_tol``; ``null`` claims a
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
    if not math.isfinite(float(ours)):
        return False
    return math.isclose(float(claimed), float(ours), rel_tol=rel_tol, abs_tol=abs_tol)


def solution_json(result: Result, instance: Instance, *, schedule: bool = False) -> str:
    """The ``creds-solution/1`` text of ``result``: strict JSON (no NaN or Infinity)."""
    doc = json_safe(result.to_solution(instance, schedule=schedule))
    return json.dumps(doc, indent=1, allow_nan=False) + "\n"


def write_solution(result: Result, instance: Instance, path: PathLike, *, schedule: bool = False) -> Path:
    """Write ``result`` as a ``creds-solution/1`` file (strict JSON, written atomically)."""
    return atomic_write_text(path, solution_json(result, instance, schedule=schedule))
