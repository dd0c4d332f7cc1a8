"""Optimality gaps of runs: one definition, three kinds of reference, never mixed.

The gap of a run against a reference is lexicographic like the objective
(:func:`instances.objectives.gap`): ``missed`` = extra fires the run misses
(reference count minus the run's count), and, where the counts tie, the
relative gap ``rel = (figure - reference) / reference``
(:func:`instances.objectives.rel_gap`; relative to the **reference**). Three
kinds of reference are kept apart, each in its own columns:

``opt`` (a proven optimum)
    the best plan of a run with status ``optimal`` in the store (a solve under
    full observability), or a proven entry of a reference file
    (:mod:`analysis.reference`; the shipped ``best.csv`` are used
    automatically). The gap is exact; below zero it is an inconsistency
    (``negative``).
``best`` (a best-known value, not proven; only without a proven optimum)
    the best incumbent of a time-limited exact run in the store, or a
    reference file's unproven best value. The optimum is at most this value,
    so the gap to it is a **lower estimate** of the gap to the optimum; a run
    below it has found a new best value (``below_best``; ``creds best``
    records it).
``bound`` (a proven bound; only without a proven optimum)
    the tightest bound an exact run proved or a reference file holds (least
    upper bound on the count; at that count, the greatest lower bound on the
    figure). The gap to it is an **upper estimate** of the gap to the
    optimum; below zero it is an inconsistency.

The columns ``ref_kind`` / ``ref_value`` / ``gap_rel`` / ``gap_missed`` hold
the run's *primary* reference (``optimum``, else ``bound``, else
``best_known``, else ``none``), always with its kind stated; tables and
plots use the per-kind columns and never average across kinds.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from typing import Any

import numpy as np
import pandas as pd

from instances import InputError, objectives

from .reference import ReferenceSet

#: Relative tolerance under which a run ties its reference.
OPT_RTOL = 1e-6

#: The three kinds of reference: column prefix, primary-kind name, what the gap means.
KINDS = (("opt", "optimum", "gap to a proven optimum"),
         ("best", "best_known", "gap to a best-known value (not proven): a lower estimate of the gap to the optimum"),
         ("bound", "bound", "gap to a proven bound: an upper estimate of the gap to the optimum"))


def references(df: pd.DataFrame) -> pd.DataFrame:
    """One store reference per ``(instance_hash, objective)``: the optimum if proven, else the bound.

    Returns a frame indexed by ``(instance_hash, objective)`` with columns
    ``ref_kind`` (``optimum``/``bound``), ``ref_mitigated``, ``ref_value``,
    ``ref_method``; from the stored static solves of ``df`` only (see
    :func:`with_gaps` for the gaps, which also use reference files).
    """
    rows: list[dict[str, Any]] = []
    ok = df[(df["kind"] == "solve") & (df["status"] != "error")]
    for (h, obj), g in ok.groupby(["instance_hash", "objective"], sort=True):
        s = _store_refs(g, str(obj))
        if s["opt"] is not None:
            m, v, meth = s["opt"]
            rows.append({"instance_hash": h, "objective": obj, "ref_kind": "optimum",
                         "ref_mitigated": m, "ref_value": v, "ref_method": meth})
        elif s["bound"] is not None:
            m, v, meth = s["bound"]
            rows.append({"instance_hash": h, "objective": obj, "ref_kind": "bound",
                         "ref_mitigated": m, "ref_value": v, "ref_method": meth})
    cols = ["instance_hash", "objective", "ref_kind", "ref_mitigated", "ref_value", "ref_method"]
    return pd.DataFrame(rows, columns=cols).set_index(["instance_hash", "objective"])


def _full(g: pd.DataFrame) -> pd.Series:
    """Whether each row is a solve under full observability."""
    if "observability" in g.columns:
        return g["observability"].fillna("full") == "full"
    if "params" in g.columns:
        return g["params"].map(_obs_of) == "full"
    return pd.Series(True, index=g.index)


def _obs_of(p: Any) -> str:
    if isinstance(p, str):
        try:
            p = json.loads(p)
        except json.JSONDecodeError:
            return "full"
    return str(p.get("observability", "full")) if isinstance(p, Mapping) else "full"


Ref = tuple[float, float, str]  # (mitigated, figure, source)


def _store_refs(g: pd.DataFrame, obj: str) -> dict[str, Ref | None]:
    """Optimum, best exact incumbent and tightest bound among the stored solves ``g`` of one instance."""
    full = g[_full(g)]
    out: dict[str, Ref | None] = {"opt": None, "best": None, "bound": None}
    opt = full[full["status"] == "optimal"]
    if len(opt):
        k = min(range(len(opt)), key=lambda i: (-float(opt["mitigated"].iloc[i]), float(opt[obj].iloc[i])))
        out["opt"] = (float(opt["mitigated"].iloc[k]), float(opt[obj].iloc[k]), str(opt["method"].iloc[k]))
    proof = _full(g) & (g["status"] == "optimal")
    # best-known candidates: exact incumbents that are not proofs (a partial-observability
    # "optimal" plan is optimal for a smaller problem, but still a plan of this one)
    if "method_kind" in g.columns:
        exact = g[(g["method_kind"] == "exact") & ~proof]
    else:
        exact = g[g["bound_mitigated"].notna() & ~proof]
    if len(exact):
        k = min(range(len(exact)), key=lambda i: (-float(exact["mitigated"].iloc[i]), float(exact[obj].iloc[i])))
        out["best"] = (float(exact["mitigated"].iloc[k]), float(exact[obj].iloc[k]), str(exact["method"].iloc[k]))
    b = full[full["bound_mitigated"].notna()]
    if len(b):
        m_ub = float(b["bound_mitigated"].astype(float).min())
        at = b[b["bound_mitigated"].astype(float) == m_ub]
        vals = at["bound_value"].dropna().astype(float)
        value = float(vals.max()) if len(vals) else 0.0
        meth = at.loc[vals.idxmax(), "method"] if len(vals) else at.iloc[0]["method"]
        out["bound"] = (m_ub, value, str(meth))
    return out


def _better(a: Ref, b: Ref | None) -> bool:
    return b is None or (-a[0], a[1]) < (-b[0], b[1])


def _tighter(a: Ref, b: Ref | None) -> bool:
    return b is None or (a[0], -a[1]) < (b[0], -b[1])


def reference_of(store: dict[str, Ref | None], entry: Any) -> dict[str, Ref | None]:
    """The references of one instance from its store part and its reference-file ``entry``.

    A proven optimum (the better of store and file) suppresses the other two
    kinds; otherwise the best-known value is the better of the store's best
    exact incumbent and the file's unproven best value, and the bound the
    tighter of the store's and the file's. Each reference is
    ``(mitigated, figure, source)`` or ``None``.
    """
    opt, best, bound = store["opt"], store["best"], store["bound"]
    if entry is not None:
        src = f"{entry.source} ({entry.best_method})" if entry.best_method else entry.source
        if entry.has_best:
            cand = (float(entry.best_mitigated), float(entry.best_value), src)
            if entry.proven:
                if _better(cand, opt) or (opt is not None and cand[:2] == opt[:2]):
                    opt = cand
            elif _better(cand, best):
                best = cand
        if entry.has_bound:
            bsrc = f"{entry.source} ({entry.bound_method})" if entry.bound_method else entry.source
            bc = (float(entry.bound_mitigated), float(entry.bound_value or 0.0), bsrc)
            if _tighter(bc, bound):
                bound = bc
    if opt is not None:
        return {"opt": opt, "best": None, "bound": None}
    return {"opt": None, "best": best, "bound": bound}


def with_gaps(df: pd.DataFrame, refs: ReferenceSet | None = None) -> pd.DataFrame:
    """``df`` with the references and gaps of each run, one set of columns per kind.

    For each kind ``K`` in ``opt``, ``best``, ``bound`` (see the module
    docstring): ``K_mitigated``, ``K_value``, ``K_source`` (the reference;
    ``nan``/``""`` when the run has none of that kind), ``gap_K_missed``
    (extra fires missed) and ``gap_K_rel`` (relative gap, ``nan`` when the
    counts differ). Also ``at_optimum`` (ties a proven optimum),
    ``negative`` (better than a proven optimum or bound: an inconsistency),
    ``below_best`` (better than a best-known value: a new best) and the
    primary reference ``ref_kind``, ``ref_mitigated``, ``ref_value``,
    ``ref_source``, ``gap_missed``, ``gap_rel``. Missions and failed runs
    have no reference.

    Parameters
    ----------
    df : DataFrame
        Stored rows (as :func:`analysis.report.prepare` returns them).
    refs : ReferenceSet, optional
        Reference entries (by instance name and content hash), e.g.
        :func:`analysis.reference.available`; only the store's runs when
        ``None``.
    """
    out = df.copy()
    solves = out[(out["kind"] == "solve") & (out["status"] != "error")]
    store: dict[tuple[str, str], dict[str, Ref | None]] = {
        (str(h), str(obj)): _store_refs(g, str(obj))
        for (h, obj), g in solves.groupby(["instance_hash", "objective"], sort=True)}
    cols: dict[str, list[Any]] = {c: [] for c in (
        "opt_mitigated", "opt_value", "opt_source", "best_mitigated", "best_value", "best_source",
        "bound_ref_mitigated", "bound_ref_value", "bound_source",
        "gap_opt_missed", "gap_opt_rel", "gap_best_missed", "gap_best_rel",
        "gap_bound_missed", "gap_bound_rel", "at_optimum", "negative", "below_best",
        "ref_kind", "ref_mitigated", "ref_value", "ref_source", "gap_missed", "gap_rel")}
    names = out["instance_name"] if "instance_name" in out.columns else pd.Series("", index=out.index)
    for r, name in zip(out.itertuples(), names, strict=True):
        rs: dict[str, Ref | None] = {"opt": None, "best": None, "bound": None}
        if r.kind == "solve" and r.status != "error":
            entry = refs.get(str(name), str(r.instance_hash), str(r.objective)) if refs is not None else None
            _check_entry(entry, r.n_fires)
            rs = reference_of(store.get((str(r.instance_hash), str(r.objective)),
                                        {"opt": None, "best": None, "bound": None}), entry)
        gaps: dict[str, dict[str, float]] = {}
        for k, _, _ in KINDS:
            ref = rs[k]
            pre = "bound_ref" if k == "bound" else k
            if ref is None:
                cols[f"{pre}_mitigated"].append(math.nan)
                cols[f"{pre}_value"].append(math.nan)
                cols[f"{k}_source"].append("")
                cols[f"gap_{k}_missed"].append(math.nan)
                cols[f"gap_{k}_rel"].append(math.nan)
                continue
            g = objectives.gap({"mitigated": r.mitigated, r.objective: getattr(r, r.objective)},
                               {"mitigated": ref[0], r.objective: ref[1]}, r.objective)
            gaps[k] = g
            cols[f"{pre}_mitigated"].append(ref[0])
            cols[f"{pre}_value"].append(ref[1])
            cols[f"{k}_source"].append(ref[2])
            cols[f"gap_{k}_missed"].append(g["missed_extra"])
            cols[f"gap_{k}_rel"].append(g["rel"])

        def below(g: dict[str, float] | None) -> bool:
            return g is not None and (g["missed_extra"] < 0 or (g["missed_extra"] == 0 and g["rel"] < -OPT_RTOL))

        go = gaps.get("opt")
        cols["at_optimum"].append(bool(go is not None and go["missed_extra"] == 0 and abs(go["rel"]) <= OPT_RTOL))
        cols["negative"].append(below(go) or below(gaps.get("bound")))
        cols["below_best"].append(below(gaps.get("best")))
        for k, kind, _ in (KINDS[0], KINDS[2], KINDS[1]):  # primary: optimum, bound, best-known
            if rs[k] is not None:
                m, v, src = rs[k]  # type: ignore[misc]
                cols["ref_kind"].append(kind)
                cols["ref_mitigated"].append(m)
                cols["ref_value"].append(v)
                cols["ref_source"].append(src)
                cols["gap_missed"].append(gaps[k]["missed_extra"])
                cols["gap_rel"].append(gaps[k]["rel"])
                break
        else:
            cols["ref_kind"].append("none")
            cols["ref_source"].append("")
            for c in ("ref_mitigated", "ref_value", "gap_missed", "gap_rel"):
                cols[c].append(math.nan)
    for c, v in cols.items():
        out[c] = v
    return out


def _check_entry(entry: Any, n_fires: Any) -> None:
    """Refuse a reference entry that mitigates more fires than its instance has (file and row named)."""
    if entry is None or n_fires is None or (isinstance(n_fires, float) and math.isnan(n_fires)):
        return
    for k in ("best_mitigated",):
        v = getattr(entry, k)
        if v is not None and v > int(n_fires):
            raise InputError(f"{v} fires mitigated on an instance of {int(n_fires)} fires "
                             f"({entry.name})", source=entry.source,
                             field=f"{entry.where}.{k}" if entry.where else k)


def finite(s: pd.Series) -> pd.Series:
    """``s`` as floats without ``nan`` and infinities (the relative gaps that are defined)."""
    return s.astype(float).replace([np.inf, -np.inf], np.nan).dropna()
