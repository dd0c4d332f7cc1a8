"""Instance axes (team, load per UAV, layout, ignition, spread...) and success and gap along them.

An instance's **axes** are the properties a benchmark set varies. A set that
records them stores them in its instances' documents as ``meta["axes"]``, a
dict such as ``{"team": "heterogeneous", "fires_per_uav": 5, "layout":
"clustered", "ignition": "popup", "spread": "high"}``; the results store keeps
each instance document (table ``instances``). Without ``meta["axes"]``, what
the problem data give is derived (:func:`derive_axes`); recorded axes
override derived ones of the same name.

:func:`by_axis` gives, per axis value and setting: runs, success rate with its
Wilson 95 % interval (:func:`analysis.stats.wilson`; failed runs count as
unsuccessful), and, over the runs whose instance has a proven optimum
(:mod:`analysis.gaps`), the share mitigating as many fires as the optimum
and the mean relative gap of the figure (area) where they do.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import pandas as pd

from .gaps import finite
from .stats import wilson

#: Axes derived from the problem data when the instance records none.
DERIVED = ("team", "n_uavs", "fires_per_uav", "ignition")


def derive_axes(doc: Mapping[str, Any] | None, n_uavs: Any = None, n_fires: Any = None) -> dict[str, Any]:
    """The axes of one instance: derived from its document, then its ``meta["axes"]`` over them.

    Derived: ``team`` (``homogeneous`` when every UAV has the same speed and
    quench rate, else ``heterogeneous``), ``n_uavs``, ``fires_per_uav``
    (``round(n_fires / n_uavs)``) and ``ignition`` (``popup`` when a fire
    ignites after 0, else ``zero``). Without a document only ``n_uavs`` and
    ``fires_per_uav`` are derived, from ``n_uavs`` and ``n_fires``.

    Parameters
    ----------
    doc
        The ``creds-instance/1`` document, or ``None``.
    n_uavs, n_fires
        The sizes of the instance, used without a document.

    Returns
    -------
    dict
        Axis name to value.
    """
    out: dict[str, Any] = {}
    if doc is not None:
        uavs = list(doc.get("uavs") or [])
        fires = list(doc.get("fires") or [])
        if uavs:
            same = len({(float(u.get("speed", 0)), float(u.get("quench_rate", 0))) for u in uavs}) == 1
            out["team"] = "homogeneous" if same else "heterogeneous"
            n_uavs, n_fires = len(uavs), len(fires)
        if fires:
            popup = any(float(f.get("ignition_time") or 0.0) > 0.0 for f in fires)
            out["ignition"] = "popup" if popup else "zero"
    try:
        m, n = int(n_uavs), int(n_fires)
    except (TypeError, ValueError):
        m = n = 0
    if m > 0:
        out["n_uavs"] = m
        out["fires_per_uav"] = round(n / m)
    out = {k: out[k] for k in DERIVED if k in out}
    meta = doc.get("meta") if doc is not None else None
    axes = meta.get("axes") if isinstance(meta, Mapping) else None
    if isinstance(axes, Mapping):
        out.update({str(k): v for k, v in axes.items()})
    return out


def instance_axes(df: pd.DataFrame, docs: Mapping[str, Mapping[str, Any] | None]) -> pd.DataFrame:
    """The axes of every instance of ``df``, one row per content hash.

    Parameters
    ----------
    df : DataFrame
        Stored runs (``instance_hash``, ``n_uavs``, ``n_fires``).
    docs : mapping
        Content hash to the stored instance document (``None`` if not stored).

    Returns
    -------
    DataFrame
        Indexed by ``instance_hash``; one column per axis (``None`` where an
        instance lacks it) and ``axes_source`` (``meta``, ``derived`` or
        ``sizes``: no stored document).
    """
    recs = []
    first = df.drop_duplicates("instance_hash")
    for h, m, n in zip(first["instance_hash"], first["n_uavs"], first["n_fires"], strict=True):
        doc = docs.get(str(h))
        rec: dict[str, Any] = {"instance_hash": h, **derive_axes(doc, m, n)}
        meta = (doc or {}).get("meta")
        rec["axes_source"] = ("sizes" if doc is None else
                              "meta" if isinstance(meta, Mapping) and isinstance(meta.get("axes"), Mapping)
                              else "derived")
        recs.append(rec)
    out = pd.DataFrame(recs)
    return out.set_index("instance_hash") if len(out) else pd.DataFrame(
        columns=["axes_source"], index=pd.Index([], name="instance_hash"))


def value_text(v: Any) -> str:
    """An axis value as text: integers without a decimal point, other numbers in ``%g``."""
    if isinstance(v, bool) or v is None:
        return str(v)
    if isinstance(v, float) and v.is_integer():
        return str(int(v))
    if isinstance(v, float):
        return f"{v:g}"
    return str(v)


def value_order(values: Any) -> list[str]:
    """Axis values (text) in order: numbers ascending, then the others alphabetically."""
    def key(x: str) -> tuple[int, float, str]:
        try:
            return (0, float(x), x)
        except ValueError:
            return (1, 0.0, x)

    return sorted({str(v) for v in values}, key=key)


def by_axis(df: pd.DataFrame, axes: pd.DataFrame, by: str = "method") -> pd.DataFrame:
    """Success and gap to the proven optimum per axis, axis value and setting.

    Parameters
    ----------
    df : DataFrame
        Stored runs with their gaps (:func:`analysis.report.load`).
    axes : DataFrame
        :func:`instance_axes` of ``df``.
    by : str
        The column naming a run's setting.

    Returns
    -------
    DataFrame
        Long: ``axis``, ``value`` (text), ``by``, ``runs``, ``successes``,
        ``success_pct``, ``wilson_lo_pct``, ``wilson_hi_pct`` (95 %),
        ``opt_runs`` (runs with a proven optimum), ``opt_count_pct`` (of
        those, the share mitigating as many fires as the optimum) and
        ``opt_gap_mean_pct`` (their mean relative gap where they do).
    """
    cols = ["axis", "value", by, "runs", "successes", "success_pct", "wilson_lo_pct",
            "wilson_hi_pct", "opt_runs", "opt_count_pct", "opt_gap_mean_pct"]
    names = [c for c in axes.columns if c != "axes_source"]
    if df.empty or not names:
        return pd.DataFrame(columns=cols)
    ok = df["ok"] if "ok" in df.columns else (df["success"].fillna(False).astype(bool)
                                              & (df["status"] != "error"))
    d = df.assign(_ok=ok.astype(bool))
    recs = []
    for axis in names:
        vals = d["instance_hash"].map(axes[axis])
        d2 = d.assign(_value=[None if v is None or (isinstance(v, float) and math.isnan(v))
                              else value_text(v) for v in vals])
        d2 = d2[d2["_value"].notna()]
        order = value_order(d2["_value"])
        for v in order:
            for k, g in d2[d2["_value"] == v].groupby(by, sort=True):
                n, s = len(g), int(g["_ok"].sum())
                lo, hi = wilson(s, n)
                with_opt = g[g["gap_opt_missed"].notna()] if "gap_opt_missed" in g.columns else g.iloc[:0]
                tied = with_opt[with_opt["gap_opt_missed"] <= 0]
                rel = finite(tied["gap_opt_rel"]) if len(tied) else pd.Series(dtype=float)
                recs.append({"axis": axis, "value": v, by: k, "runs": n, "successes": s,
                             "success_pct": 100.0 * s / n, "wilson_lo_pct": lo, "wilson_hi_pct": hi,
                             "opt_runs": len(with_opt),
                             "opt_count_pct": 100.0 * len(tied) / len(with_opt) if len(with_opt) else math.nan,
                             "opt_gap_mean_pct": 100.0 * float(rel.mean()) if len(rel) else math.nan})
    return pd.DataFrame(recs, columns=cols)
