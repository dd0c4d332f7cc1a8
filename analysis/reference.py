"""Reference values of instances: proven optima, best-known values and proven bounds.

Like the best-known-solutions files of routing benchmarks, a *reference file*
holds, per instance and objective, the best plan known (its figures, whether
it is a proven optimum, the method that found it, when and with which toolkit
version) and the tightest proven bound. Entries are keyed by the instance's
**name and content hash**: an entry applies to a run only when both match, so
an edited instance never inherits the value of its old version.

Two layouts are read, CSV or JSON:

* the shipped ``best.csv`` of each library set (``instances/library/<set>/``,
  written by ``benchmarks/build_library.py``): columns ``name``, ``hash``,
  ``best_method``, ``best_mitigated``, ``best_area``, ``proven``,
  ``bound_mitigated``, ``bound_area``, ``bound_method``, ... (objective
  ``area``);
* the general layout, which ``creds best`` writes for any objective: the same
  columns with ``objective``, ``best_value`` and ``bound_value`` in place of
  ``best_area`` and ``bound_area``, plus ``best_runtime_s``, ``found_at`` (UTC)
  and ``toolkit_version``. A JSON file is ``{"format": "creds-reference/1",
  "references": [row, ...]}`` (or a plain list of rows) with the same fields.

The shipped files are used automatically (:func:`shipped`); a user's file is
given with ``--reference FILE``. :func:`update_from_store` folds a results
store into a reference set keeping only proven or better values (``creds
best``).
"""

from __future__ import annotations

import csv
import datetime as _dt
import io
import json
import math
import os
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import pandas as pd

from instances import InputError, objectives

#: Format tag of a JSON reference file.
FORMAT = "creds-reference/1"

#: Columns of the general layout, in the order they are written.
COLUMNS = ("name", "hash", "objective", "n_uavs", "n_fires", "best_method", "best_mitigated",
           "best_value", "proven", "bound_mitigated", "bound_value", "bound_method",
           "best_runtime_s", "found_at", "toolkit_version", "best_routes")

_KNOWN = set(COLUMNS) | {"best_area", "bound_area"}

#: A proof within this many seconds makes an instance ``easy`` (the ``status`` column of a
#: reference file: ``easy``, ``hard`` or ``open``, as MIPLIB tags its instances).
EASY_S = 60.0


def status_of(proven: bool, proof_s: float | None) -> str:
    """``easy`` (proven within :data:`EASY_S` s), ``hard`` (proven, slower or time unknown) or
    ``open`` (no proof)."""
    if not proven:
        return "open"
    return "easy" if proof_s is not None and proof_s <= EASY_S else "hard"


#: Relative tolerance within which a reference entry agrees with a stored proof (that of the
#: gaps, :data:`analysis.gaps.OPT_RTOL`): two exact solvers' optima differ by rounding only.
PROOF_RTOL = 1e-6


@dataclass(frozen=True)
class Reference:
    """The reference of one instance (name and content hash) and objective.

    Attributes
    ----------
    name, hash, objective
        The key: instance name, instance content hash, objective.
    best_mitigated, best_value
        The best plan known: fires mitigated and figure (``None`` if none).
    proven
        Whether the best plan is a proven optimum.
    bound_mitigated, bound_value
        The tightest proven bound: an upper bound on the count and, at that
        count, a lower bound on the figure (``None`` if none).
    best_method, bound_method
        The methods that found the best plan and proved the bound.
    source
        Where the entry was read from (a file name, ``lib:<set>``).
    extra
        The other fields of the entry (routes, provenance, unknown columns),
        kept when the file is written back.
    where
        The row of the file it was read from (``row 3``, ``references[0]``),
        for messages.
    """

    @property
    def origin(self) -> str:
        """``<source>: <row>`` (what a message names)."""
        return ": ".join(p for p in (self.source, self.where) if p)

    name: str
    hash: str
    objective: str = objectives.CANONICAL
    best_mitigated: int | None = None
    best_value: float | None = None
    proven: bool = False
    bound_mitigated: int | None = None
    bound_value: float | None = None
    best_method: str = ""
    bound_method: str = ""
    source: str = ""
    extra: dict[str, Any] = field(default_factory=dict, compare=False)
    where: str = field(default="", compare=False)

    @property
    def key(self) -> tuple[str, str, str]:
        """``(name, hash, objective)``."""
        return (self.name, self.hash, self.objective)

    @property
    def has_best(self) -> bool:
        """Whether the entry holds a best plan."""
        return self.best_mitigated is not None and self.best_value is not None

    @property
    def has_bound(self) -> bool:
        """Whether the entry holds a proven bound (the count at least)."""
        return self.bound_mitigated is not None

    def best_figures(self) -> dict[str, float]:
        """The best plan as a figures mapping (for :func:`instances.objectives.compare`)."""
        return {"mitigated": float(self.best_mitigated or 0), self.objective: float(self.best_value or 0.0)}


class ReferenceSet:
    """Reference entries keyed by ``(name, hash, objective)``."""

    def __init__(self, refs: Iterable[Reference] = ()) -> None:
        self._refs: dict[tuple[str, str, str], Reference] = {}
        for r in refs:
            self.add(r)

    def __len__(self) -> int:
        return len(self._refs)

    def __iter__(self) -> Any:
        return iter(self._refs.values())

    def get(self, name: str, instance_hash: str, objective: str) -> Reference | None:
        """The entry of an instance (name **and** hash must match) and objective, or ``None``."""
        return self._refs.get((str(name), str(instance_hash), str(objective)))

    def add(self, ref: Reference) -> None:
        """Add ``ref``; an entry with the same key is merged, keeping the better values."""
        old = self._refs.get(ref.key)
        self._refs[ref.key] = ref if old is None else merge(old, ref)

    def update(self, other: Iterable[Reference]) -> ReferenceSet:
        """Merge every entry of ``other`` into this set; returns ``self``."""
        for r in other:
            self.add(r)
        return self

    def entries(self) -> list[Reference]:
        """The entries sorted by name, objective."""
        return sorted(self._refs.values(), key=lambda r: (r.name, r.objective, r.hash))


def merge(a: Reference, b: Reference) -> Reference:
    """One entry from two of the same key: the better best plan, the tighter bound.

    A proven optimum wins a tie with an unproven equal value; a strictly
    better plan wins over everything (it is a real plan). The bound is the
    least count bound, and at that count the greatest figure bound.
    """
    best = a
    if b.has_best and (not a.has_best or _better(b, a) < 0 or (_better(b, a) == 0 and b.proven and not a.proven)):
        best = b
    out = replace(best, extra={**a.extra, **b.extra, **best.extra})
    if best is b and a.has_best and _better(b, a) == 0 and a.proven:
        out = replace(out, proven=True)
    bounds = [r for r in (a, b) if r.has_bound]
    if bounds:
        tb = min(bounds, key=lambda r: (int(r.bound_mitigated or 0),
                                        -(r.bound_value if r.bound_value is not None else -math.inf)))
        out = replace(out, bound_mitigated=tb.bound_mitigated, bound_value=tb.bound_value,
                      bound_method=tb.bound_method)
    return out


def _better(a: Reference, b: Reference) -> int:
    return objectives.compare(a.best_figures(), b.best_figures(), a.objective)


# ------------------------------------------------------------------ reading
def _opt_float(v: Any, where: str, src: str) -> float | None:
    if v is None or (isinstance(v, str) and not v.strip()):
        return None
    try:
        x = float(v)
    except (TypeError, ValueError):
        raise InputError(f"not a number: {v!r}", source=src, field=where) from None
    if math.isnan(x):
        return None
    if not math.isfinite(x):
        raise InputError(f"must be finite, got {v!r}", source=src, field=where)
    return x


def _opt_int(v: Any, where: str, src: str) -> int | None:
    x = _opt_float(v, where, src)
    if x is None:
        return None
    if x != int(x) or x < 0:
        raise InputError(f"must be a count (a non-negative integer), got {v!r}", source=src, field=where)
    return int(x)


def _flag(v: Any, where: str, src: str) -> bool:
    if isinstance(v, bool):
        return v
    s = str(v).strip().lower() if v is not None else ""
    if s in ("true", "1", "yes"):
        return True
    if s in ("false", "0", "no", ""):
        return False
    raise InputError(f"must be true or false, got {v!r}", source=src, field=where)


def from_record(rec: Mapping[str, Any], *, source: str = "", where: str = "") -> Reference:
    """A :class:`Reference` from one row of either layout (see the module docstring)."""
    def f(k: str) -> str:
        return f"{where}.{k}" if where else k

    for k in ("name", "hash"):
        if not str(rec.get(k) or "").strip():
            raise InputError("missing (every entry needs the instance name and content hash)",
                             source=source, field=f(k))
    obj = str(rec.get("objective") or "").strip() or objectives.CANONICAL
    try:
        objectives.check_objective(obj)
    except ValueError as exc:
        raise InputError(str(exc), source=source, field=f("objective")) from None
    best_key = "best_value" if "best_value" in rec else f"best_{obj}"
    bound_key = "bound_value" if "bound_value" in rec else f"bound_{obj}"
    ref = Reference(
        name=str(rec["name"]).strip(), hash=str(rec["hash"]).strip().lower(), objective=obj,
        best_mitigated=_opt_int(rec.get("best_mitigated"), f("best_mitigated"), source),
        best_value=_opt_float(rec.get(best_key), f(best_key), source),
        proven=_flag(rec.get("proven"), f("proven"), source),
        bound_mitigated=_opt_int(rec.get("bound_mitigated"), f("bound_mitigated"), source),
        bound_value=_opt_float(rec.get(bound_key), f(bound_key), source),
        best_method=str(rec.get("best_method") or ""), bound_method=str(rec.get("bound_method") or ""),
        source=source,
        extra={k: v for k, v in rec.items() if k not in _KNOWN or k in (
            "n_uavs", "n_fires", "best_runtime_s", "found_at", "toolkit_version", "best_routes")})
    if ref.proven and not ref.has_best:
        raise InputError("a proven entry needs best_mitigated and its figure", source=source,
                         field=f("proven"))
    _check_values(ref, rec, source, f)
    return replace(ref, where=where)


def _check_values(ref: Reference, rec: Mapping[str, Any], source: str, f: Any) -> None:
    """Refuse values no instance can have (one line naming the file, the row and the field).

    Figures are never negative; a destroyed area of 0 with fires mitigated is
    impossible for fires that burn (the figure is the area the mitigated fires
    destroyed), so a proven or best area must be positive when it counts
    fires; a count above the instance's ``n_fires`` (when the row gives it),
    a best plan above its own proven count bound, and ``best_routes`` that do
    not parse as routes (``{"UAV": ["fire", ...]}`` or a list of lists) are
    refused.
    """
    best_key = "best_value" if "best_value" in rec else f"best_{ref.objective}"
    bound_key = "bound_value" if "bound_value" in rec else f"bound_{ref.objective}"
    for key, v in ((best_key, ref.best_value), (bound_key, ref.bound_value)):
        if v is not None and v < 0:
            raise InputError(f"must be non-negative (a {ref.objective} figure), got {v!r}",
                             source=source, field=f(key))
    if (ref.objective == objectives.AREA.name and ref.best_value is not None and ref.best_value <= 0
            and (ref.best_mitigated or 0) > 0):
        raise InputError(f"a destroyed area of {ref.best_value!r} with {ref.best_mitigated} fires "
                         "mitigated is impossible (it must be positive)", source=source,
                         field=f(best_key))
    n_fires = _opt_int(rec.get("n_fires"), f("n_fires"), source)
    if n_fires is not None and ref.best_mitigated is not None and ref.best_mitigated > n_fires:
        raise InputError(f"{ref.best_mitigated} fires mitigated on an instance of {n_fires} fires",
                         source=source, field=f("best_mitigated"))
    if (ref.best_mitigated is not None and ref.bound_mitigated is not None
            and ref.best_mitigated > ref.bound_mitigated):
        raise InputError(f"the best plan mitigates {ref.best_mitigated} fires, above the entry's "
                         f"proven bound of {ref.bound_mitigated}", source=source,
                         field=f("best_mitigated"))
    routes = rec.get("best_routes")
    if routes is not None and not (isinstance(routes, str) and not routes.strip()):
        if not _routes_ok(routes):
            text = routes if isinstance(routes, str) else json.dumps(routes)
            raise InputError(f"not routes ({{\"UAV\": [\"fire\", ...]}}): {text[:40]!r}",
                             source=source, field=f("best_routes"))


def _routes_ok(v: Any) -> bool:
    """Whether ``v`` (JSON text or decoded) is routes: UAV -> list of fire ids, or a list of lists."""
    if isinstance(v, str):
        try:
            v = json.loads(v)
        except json.JSONDecodeError:
            return False
    if v is None:  # no plan recorded
        return True

    def ids(x: Any) -> bool:
        return isinstance(x, list) and all(isinstance(i, (str, int)) and not isinstance(i, bool)
                                           for i in x)

    if isinstance(v, Mapping):
        return all(isinstance(k, str) and ids(x) for k, x in v.items())
    return isinstance(v, list) and all(ids(x) for x in v)


def read(path: str | os.PathLike[str], *, label: str | None = None) -> ReferenceSet:
    """Read a reference file (``.csv`` or ``.json``).

    Raises
    ------
    InputError
        Unreadable file, unknown layout, a missing key or a malformed value
        (one line naming the file and the field).
    """
    p = Path(path)
    src = label or p.name
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError("no such reference file", source=str(path)) from None
    except (IsADirectoryError, UnicodeDecodeError, PermissionError) as exc:
        raise InputError(f"cannot read the reference file ({type(exc).__name__})", source=str(path)) from None
    return parse(text, source=src, json_format=p.suffix.lower() == ".json")


def parse(text: str, *, source: str = "", json_format: bool = False) -> ReferenceSet:
    """Parse the text of a reference file (CSV, or JSON with ``json_format``)."""
    recs: list[Mapping[str, Any]]
    if json_format:
        try:
            doc = json.loads(text)
        except json.JSONDecodeError as exc:
            raise InputError(f"malformed JSON ({exc.msg} at line {exc.lineno})", source=source) from None
        if isinstance(doc, Mapping):
            if doc.get("format") not in (None, FORMAT):
                raise InputError(f"unknown format {doc.get('format')!r}; expected {FORMAT}",
                                 source=source, field="format")
            doc = doc.get("references")
        if not isinstance(doc, list) or not all(isinstance(r, Mapping) for r in doc):
            raise InputError("expected a list of entries (objects)", source=source, field="references")
        recs = doc
        where = "references[{}]"
    else:
        reader = csv.DictReader(io.StringIO(text))
        cols = reader.fieldnames or []
        missing = [c for c in ("name", "hash") if c not in cols]
        if missing:
            raise InputError(f"missing column {missing[0]!r} (columns: {', '.join(cols) or 'none'})",
                             source=source)
        recs = list(reader)
        where = "row {}"
    out = ReferenceSet()
    seen: dict[tuple[str, str, str], str] = {}
    for k, rec in enumerate(recs):
        row = where.format(k + 2 if not json_format else k)
        ref = from_record(rec, source=source, where=row)
        if ref.key in seen:  # the last would silently win: refuse the file
            raise InputError(f"a second entry for {ref.name} ({ref.objective}, the same content "
                             f"hash) after {seen[ref.key]}: keep one", source=source, field=row)
        seen[ref.key] = row
        out.add(ref)
    return out


def read_many(paths: Iterable[str | os.PathLike[str]]) -> ReferenceSet:
    """The merged entries of several reference files."""
    out = ReferenceSet()
    for p in paths:
        out.update(read(p))
    return out


def shipped() -> ReferenceSet:
    """The reference entries of the shipped library sets (``instances/library/*/best.csv``)."""
    from instances import library

    out = ReferenceSet()
    for best in sorted(library.ROOT.glob("*/best.csv")):
        out.update(read(best, label=f"lib:{best.parent.name}"))
    return out


def available(paths: Iterable[str | os.PathLike[str]] = ()) -> ReferenceSet:
    """The shipped entries merged with those of the user's files ``paths``."""
    return shipped().update(read_many(paths))


# ------------------------------------------------------------------ writing
def to_record(ref: Reference, *, legacy: bool = False) -> dict[str, Any]:
    """One row of ``ref`` (``legacy``: the shipped ``best.csv`` column names, area only)."""
    val = "best_area" if legacy else "best_value"
    bval = "bound_area" if legacy else "bound_value"
    rec: dict[str, Any] = {"name": ref.name, "hash": ref.hash}
    if not legacy:
        rec["objective"] = ref.objective
    rec.update({"n_uavs": ref.extra.get("n_uavs", ""), "n_fires": ref.extra.get("n_fires", ""),
                "best_method": ref.best_method,
                "best_mitigated": "" if ref.best_mitigated is None else ref.best_mitigated,
                val: "" if ref.best_value is None else repr(float(ref.best_value)),
                "proven": bool(ref.proven),
                "bound_mitigated": "" if ref.bound_mitigated is None else ref.bound_mitigated,
                bval: "" if ref.bound_value is None else repr(float(ref.bound_value)),
                "bound_method": ref.bound_method})
    for k, v in ref.extra.items():
        rec.setdefault(k, json.dumps(v, sort_keys=True) if isinstance(v, (list, dict)) else v)
    for k in ("best_runtime_s", "found_at", "toolkit_version", "best_routes"):
        rec.setdefault(k, "")
    return rec


def write(refs: ReferenceSet, path: str | os.PathLike[str], *, legacy: bool | None = None) -> Path:
    """Write ``refs`` to ``path`` (CSV or, for ``.json``, JSON), atomically (temporary file, rename).

    ``legacy`` (default: when every entry is for the canonical objective and the file
    already exists in the shipped layout) keeps the ``best_area`` and
    ``bound_area`` column names.
    """
    p = Path(path)
    entries = refs.entries()
    if p.suffix.lower() == ".json":
        doc = {"format": FORMAT, "references": [_json_rec(to_record(r)) for r in entries]}
        text = json.dumps(doc, indent=1, allow_nan=False) + "\n"
    else:
        if legacy is None:
            legacy = all(r.objective == objectives.CANONICAL for r in entries) and _is_legacy(p)
        recs = [to_record(r, legacy=legacy) for r in entries]
        cols: list[str] = []
        for rec in recs:
            cols += [c for c in rec if c not in cols]
        if not cols:
            cols = list(COLUMNS)
        buf = io.StringIO()
        w = csv.DictWriter(buf, fieldnames=cols, lineterminator="\n", restval="")
        w.writeheader()
        w.writerows(recs)
        text = buf.getvalue()
    p.parent.mkdir(parents=True, exist_ok=True)
    tmp = p.with_name(f".{p.name}.tmp-{os.getpid()}")
    tmp.write_text(text, encoding="utf-8")
    os.replace(tmp, p)
    return p


def _is_legacy(p: Path) -> bool:
    if not p.exists():
        return False
    with open(p, newline="", encoding="utf-8") as fh:
        head = next(csv.reader(fh), [])
    return "best_area" in head and "objective" not in head


def _json_rec(rec: Mapping[str, Any]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, v in rec.items():
        if v == "":
            out[k] = None
        elif k in ("best_value", "bound_value", "best_runtime_s") and isinstance(v, str):
            out[k] = float(v)
        elif k == "best_routes" and isinstance(v, str):
            out[k] = json.loads(v)
        else:
            out[k] = v
    return out


# ------------------------------------------------------------------ from a results store
@dataclass
class UpdateSummary:
    """What :func:`update_from_store` changed."""

    added: list[str] = field(default_factory=list)
    improved: list[str] = field(default_factory=list)
    proven: list[str] = field(default_factory=list)
    bound_tightened: list[str] = field(default_factory=list)
    unchanged: int = 0
    conflicts: list[str] = field(default_factory=list)
    contradicted: list[str] = field(default_factory=list)

    def line(self) -> str:
        """One line: counts of each kind of change."""
        return (f"{len(self.added)} new, {len(self.improved)} improved, {len(self.proven)} newly "
                f"proven, {len(self.bound_tightened)} tighter bounds, {self.unchanged} unchanged"
                + (f"; {len(self.conflicts)} conflicts" if self.conflicts else "")
                + (f"; {len(self.contradicted)} entries contradicted by a stored proof (kept)"
                   if self.contradicted else ""))


def contradictions(refs: ReferenceSet, df: pd.DataFrame) -> list[str]:
    """Entries of ``refs`` that a stored proof contradicts, one message each (file and row named).

    A stored proof is a static solve under full observability with status
    ``optimal``. It contradicts an entry whose proven optimum differs from it
    (either way), and an unproven entry whose best value is better than it
    (a plan better than a proven optimum). ``df``: stored rows
    (:meth:`ResultsStore.dataframe`, or prepared ones).
    """
    if df.empty:
        return []
    obs = df["observability"] if "observability" in df.columns else df["params"].map(_observability)
    proofs = df[(df["kind"] == "solve") & (df["status"] == "optimal") & (obs.fillna("full") == "full")]
    out: dict[tuple[str, str, str], str] = {}
    for _, r in proofs.iterrows():
        obj = str(r.get("objective") or objectives.CANONICAL)
        ent = refs.get(str(r["instance_name"]), str(r["instance_hash"]), obj)
        if ent is None or not ent.has_best or ent.key in out:
            continue
        c = objectives.compare(ent.best_figures(), r.to_dict(), obj, rtol=PROOF_RTOL)
        if c == 0 or (c > 0 and not ent.proven):
            continue  # agrees, or an unproven value the proof improves on (an update, not a contradiction)
        what = "proven optimum" if ent.proven else "best-known value"
        out[ent.key] = (f"{ent.origin}: {ent.name} ({obj}): the file's {what} ({ent.best_mitigated} "
                        f"fires, {obj} {float(ent.best_value or 0.0):.6g}) contradicts the stored "
                        f"optimal run of {r['method']} ({int(r['mitigated'])} fires, {obj} "
                        f"{float(r[obj]):.6g})")
    return list(out.values())


def store_candidates(df: pd.DataFrame) -> list[Reference]:
    """One entry per stored (instance name, hash, objective): best plan, proof and tightest bound.

    ``df`` is a frame of stored rows (:meth:`ResultsStore.dataframe`). Only
    static solves that did not fail count. A plan of any method is a
    candidate best value (every stored plan was scored by the evaluator); a
    proof (status ``optimal``) and a bound count only from solves under full
    observability, since a partial-observability solve proves things about a
    smaller problem.
    """
    ok = df[(df["kind"] == "solve") & (df["status"] != "error")].copy()
    if ok.empty:
        return []
    ok["_obs"] = ok["params"].map(_observability)
    out: list[Reference] = []
    for (name, h, obj), g in ok.groupby(["instance_name", "instance_hash", "objective"], sort=True):
        if obj not in objectives.names() or obj not in ok.columns:
            continue  # an objective whose figure is no store column has no stored value
        full = g[g["_obs"] == "full"]
        order = sorted(range(len(g)), key=lambda k: (
            objectives.objective_key(g.iloc[k].to_dict(), obj),
            not (g.iloc[k]["status"] == "optimal" and g.iloc[k]["_obs"] == "full"),
            float(g.iloc[k]["runtime_s"] or 0.0)))
        best = g.iloc[order[0]]
        proven = bool(((full["status"] == "optimal")
                       & full.apply(lambda r, b=best, o=obj: objectives.compare(r.to_dict(), b.to_dict(), o) == 0,
                                    axis=1)).any()) if len(full) else False
        bnd = full[full["bound_mitigated"].notna()]
        bm: int | None = None
        bv: float | None = None
        bmeth = ""
        if len(bnd):
            bm = int(float(bnd["bound_mitigated"].min()))
            at = bnd[bnd["bound_mitigated"].astype(float) == bm]
            vals = at["bound_value"].dropna().astype(float)
            if len(vals):
                bv = float(vals.max())
                bmeth = str(at.loc[vals.idxmax(), "method"])
            else:
                bmeth = str(at.iloc[0]["method"])
        proof_s = None
        if proven:
            bm, bv = int(best["mitigated"]), float(best[obj])
            bmeth = str(best["method"])
            proof_s = float(full.loc[full["status"] == "optimal", "runtime_s"].astype(float).min())
        routes = best.get("routes")
        out.append(Reference(
            name=str(name), hash=str(h), objective=str(obj), best_mitigated=int(best["mitigated"]),
            best_value=float(best[obj]), proven=proven, bound_mitigated=bm, bound_value=bv,
            best_method=str(best["method"]), bound_method=bmeth, source="store",
            extra={"n_uavs": int(best["n_uavs"]), "n_fires": int(best["n_fires"]),
                   "best_runtime_s": repr(float(best["runtime_s"] or 0.0)),
                   "found_at": str(best.get("finished_at") or ""),
                   "toolkit_version": str(best.get("toolkit_version") or ""),
                   "best_routes": routes if isinstance(routes, str) else json.dumps(routes, sort_keys=True),
                   **({} if proof_s is None else {"proof_s": repr(round(proof_s, 3))})}))
    return out


def _observability(p: Any) -> str:
    if isinstance(p, str):
        try:
            p = json.loads(p)
        except json.JSONDecodeError:
            return "full"
    return str((p or {}).get("observability", "full")) if isinstance(p, Mapping) else "full"


def update_from_store(refs: ReferenceSet, df: pd.DataFrame) -> UpdateSummary:
    """Fold the stored runs of ``df`` into ``refs`` (in place), keeping only proven or better values.

    An entry's best plan is replaced only by a strictly better plan, or by an
    equal one that is proven optimal; its bound only by a tighter one. A plan
    better than an entry's *proven* optimum is a conflict (a wrong proof or a
    changed evaluator): it is reported and the entry left as it was.
    """
    s = UpdateSummary()
    now = _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")
    for cand in store_candidates(df):
        if not cand.extra.get("found_at"):
            cand = replace(cand, extra={**cand.extra, "found_at": now})
        label = f"{cand.name} ({cand.objective})"
        old = refs.get(*cand.key)
        if old is None:
            refs.add(cand)
            s.added.append(label)
            continue
        if (cand.proven and old.has_best
                and objectives.compare(old.best_figures(), cand.best_figures(), old.objective,
                                       rtol=PROOF_RTOL) < 0):
            # the file holds a plan better than a stored proof: one of them is wrong
            s.contradicted.append(f"{old.origin or label}: {label}: the file's "
                                  f"{'proven optimum' if old.proven else 'best-known value'} "
                                  f"{old.best_mitigated} fires, {old.best_value:.6g} is better than "
                                  f"the stored proof of {cand.bound_method or cand.best_method} "
                                  f"({cand.best_mitigated} fires, {cand.best_value:.6g})")
            continue
        if old.proven and old.has_best and _better(cand, old) < 0:
            s.conflicts.append(f"{label}: {cand.best_method} found {cand.best_mitigated} fires, "
                               f"{cand.best_value:.6g} below the proven optimum {old.best_mitigated} "
                               f"fires, {old.best_value:.6g}")
            continue
        new = merge(old, cand)
        changed = False
        if not old.has_best or (new.has_best and _better(new, old) < 0):
            s.improved.append(label)
            changed = True
        elif new.proven and not old.proven:
            s.proven.append(label)
            changed = True
        if (new.bound_mitigated, new.bound_value) != (old.bound_mitigated, old.bound_value):
            s.bound_tightened.append(label)
            changed = True
        if "status" in old.extra:  # a file that tags its instances: keep the tag current
            tagged = _with_status(old, new, cand)
            changed = changed or tagged.extra != old.extra
            new = tagged
        if changed:
            refs._refs[cand.key] = replace(new, source=old.source or new.source)
        else:
            s.unchanged += 1
    return s


def _with_status(old: Reference, new: Reference, cand: Reference) -> Reference:
    """``new`` with the ``status`` (and ``proof_s``) of its proof: the fastest proof known."""
    times = [float(r.extra["proof_s"]) for r in (old, cand)
             if r.proven and r.extra.get("proof_s") not in (None, "")]
    proof = min(times) if times else None
    extra = dict(new.extra)
    if new.proven and proof is not None:
        extra["proof_s"] = repr(round(proof, 3))
    extra["status"] = status_of(new.proven, proof if new.proven else None)
    return replace(new, extra=extra)
