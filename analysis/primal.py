"""The primal integral of exact runs (Berthold 2013), from their stored incumbent histories.

Every exact run records the incumbents its backend reported, in
``info["runner"]["history"]`` (:func:`analysis.runner._history`): entries
``{"t": seconds since the call started, "kind": "incumbent" | "bound",
"mitigated": count, "<objective>": figure}``, incumbents re-scored by the
evaluator. Following T. Berthold, *Measuring the impact of primal
heuristics*, Operations Research Letters 41 (2013):

* the **primal gap** of an incumbent ``(k, v)`` to the best-known value
  ``(k*, v*)`` of its instance (:func:`analysis.ranking.best_known`) is
  lexicographic: ``1`` when ``k < k*``, else ``|v - v*| / max(|v|, |v*|)``
  (``0`` when both are 0, and ``0`` for an incumbent at least as good as the
  best-known value); :func:`primal_gap`;
* the **primal gap function** ``p(t)`` is 1 before the first incumbent and
  the gap of the latest incumbent after it; at the run's end its returned
  plan (the row's figures) becomes the incumbent if it is better;
* the **primal integral** is ``P = integral of p(t) dt`` over ``[0, T]``,
  ``T`` the run's time limit (its runtime when it has none): seconds of
  "being 100 % off". ``P / T`` is its mean gap over the horizon, in [0, 1].

Bound entries are the dual side and are not read here.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from typing import Any

import numpy as np
import pandas as pd

from .ranking import best_known, solves


def history_of(info: Any) -> list[dict[str, Any]] | None:
    """The stored incumbent-and-bound history of a run's ``info`` (JSON text or dict), or ``None``."""
    if isinstance(info, str):
        try:
            info = json.loads(info)
        except json.JSONDecodeError:
            return None
    if not isinstance(info, dict):
        return None
    hist = (info.get("runner") or {}).get("history") if isinstance(info.get("runner"), dict) else None
    return list(hist) if isinstance(hist, list) else None


def primal_gap(mitigated: Any, value: Any, best_mitigated: float, best_value: float) -> float:
    """Berthold's primal gap of an incumbent to the best-known value, lexicographic (module docstring)."""
    if mitigated is None or value is None or math.isnan(float(mitigated)) or math.isnan(float(value)):
        return 1.0
    m, v = float(mitigated), float(value)
    if m < best_mitigated:
        return 1.0
    if m > best_mitigated or v <= best_value:
        return 0.0
    den = max(abs(v), abs(best_value))
    return 0.0 if den == 0 else min(1.0, abs(v - best_value) / den)


def primal_steps(history: Sequence[dict[str, Any]], objective: str, best_mitigated: float,
                 best_value: float, *, end: float | None = None,
                 final: tuple[float, float] | None = None) -> tuple[np.ndarray, np.ndarray]:
    """The step function ``p(t)``: times ``t_0 = 0 < t_1 < ...`` and the gap from each time on.

    Parameters
    ----------
    history
        The run's history entries (bounds are skipped).
    objective
        The name of the figure in the entries.
    best_mitigated, best_value
        The best-known value of the instance.
    end
        The run's end (its runtime, s), where its returned plan ``final``
        (``(mitigated, figure)``) becomes the incumbent if it is better.
    final
        The returned plan's count and figure.

    Returns
    -------
    tuple of arrays
        ``times`` (increasing, starting at 0) and ``gaps`` (``p(t) = gaps[i]``
        for ``times[i] <= t < times[i + 1]``); ``p`` never increases.
    """
    events = sorted((max(0.0, float(e["t"])), primal_gap(e.get("mitigated"), e.get(objective),
                                                          best_mitigated, best_value))
                    for e in history if e.get("kind") == "incumbent" and e.get("t") is not None)
    if end is not None and final is not None:
        events.append((max(0.0, float(end)), primal_gap(final[0], final[1], best_mitigated, best_value)))
    times, gaps = [0.0], [1.0]
    for t, g in sorted(events):
        if g >= gaps[-1]:
            continue  # not better than the incumbent
        if t == times[-1]:
            gaps[-1] = g
        else:
            times.append(t)
            gaps.append(g)
    return np.asarray(times, dtype=float), np.asarray(gaps, dtype=float)


def primal_integral(times: np.ndarray, gaps: np.ndarray, horizon: float) -> float:
    """``integral of p(t) dt`` over ``[0, horizon]`` of the step function :func:`primal_steps`."""
    if not horizon > 0:
        return 0.0
    edges = np.append(np.minimum(times, horizon), horizon)
    return float(np.sum(gaps * np.diff(edges)))


def step_values(times: np.ndarray, gaps: np.ndarray, at: np.ndarray) -> np.ndarray:
    """``p(t)`` of a step function at the times ``at`` (right-continuous)."""
    return gaps[np.searchsorted(times, at, side="right") - 1]


def _horizon(time_limit: Any, runtime: Any) -> float:
    for x in (time_limit, runtime):
        try:
            v = float(x)
        except (TypeError, ValueError):
            continue
        if math.isfinite(v) and v > 0:
            return v
    return math.nan


def primal_runs(df: pd.DataFrame, by: str = "method") -> tuple[pd.DataFrame, list[str]]:
    """The primal integral of every exact static solve that stored a history.

    Parameters
    ----------
    df : DataFrame
        Stored runs (:func:`analysis.report.load`), with the ``info`` column.
    by : str
        The column naming a run's setting.

    Returns
    -------
    runs : DataFrame
        Per run: ``by``, ``instance_hash``, ``instance_name``, ``objective``,
        ``seed``, ``horizon_s`` (``T``), ``first_incumbent_s`` (first time
        ``p < 1``; ``nan`` if never), ``final_gap`` (``p(T)``),
        ``primal_integral`` (``P``, s), ``primal_integral_norm`` (``P / T``),
        and ``steps`` (``(times, gaps)``, for :func:`mean_curve`).
    left_out : list of str
        The settings of exact static solves without a stored history.
    """
    s = solves(df)
    s = s[s["status"] != "error"]
    if "method_kind" in s.columns:
        s = s[s["method_kind"] == "exact"]
    best = best_known(df)
    recs, left = [], set()
    for _, r in s.iterrows():
        hist = history_of(r.get("info"))
        if hist is None:
            left.add(str(r[by]))
            continue
        obj = str(r["objective"])
        key = (r["instance_hash"], obj)
        if key not in best.index:
            continue
        bm, bv = float(best.loc[key, "best_mitigated"]), float(best.loc[key, "best_figure"])
        horizon = _horizon(r.get("time_limit"), r.get("runtime_s"))
        if horizon != horizon:
            continue
        times, gaps = primal_steps(hist, obj, bm, bv, end=r.get("runtime_s"),
                                   final=(r["mitigated"], r[obj]))
        below = times[gaps < 1.0]
        recs.append({by: r[by], "instance_hash": key[0], "instance_name": r.get("instance_name", ""),
                     "objective": obj, "seed": r["seed"], "horizon_s": horizon,
                     "first_incumbent_s": float(below[0]) if len(below) else math.nan,
                     "final_gap": float(step_values(times, gaps, np.array([horizon]))[0]),
                     "primal_integral": primal_integral(times, gaps, horizon),
                     "primal_integral_norm": primal_integral(times, gaps, horizon) / horizon,
                     "steps": (times, gaps)})
    cols = [by, "instance_hash", "instance_name", "objective", "seed", "horizon_s",
            "first_incumbent_s", "final_gap", "primal_integral", "primal_integral_norm", "steps"]
    with_history = {str(x) for x in (r[by] for r in recs)}
    return pd.DataFrame(recs, columns=cols), sorted(left - with_history)


def primal_summary(runs: pd.DataFrame, by: str = "method") -> pd.DataFrame:
    """Per objective and setting: runs, mean horizon, mean and median ``P``, mean ``P / T``."""
    cols = ["objective", by, "runs", "horizon_s", "primal_integral_mean", "primal_integral_median",
            "primal_integral_norm_mean", "final_gap_mean"]
    if runs.empty:
        return pd.DataFrame(columns=cols)
    g = runs.groupby(["objective", by], sort=True)
    out = pd.DataFrame({"runs": g.size(), "horizon_s": g["horizon_s"].mean(),
                        "primal_integral_mean": g["primal_integral"].mean(),
                        "primal_integral_median": g["primal_integral"].median(),
                        "primal_integral_norm_mean": g["primal_integral_norm"].mean(),
                        "final_gap_mean": g["final_gap"].mean()})
    return out.reset_index()[cols]


def mean_curve(runs: pd.DataFrame, by: str = "method") -> pd.DataFrame:
    """``p(t)`` averaged over the runs of each objective and setting, at every step of any of them.

    Returns
    -------
    DataFrame
        ``objective``, ``by``, ``t`` (s) and ``p_mean`` (the mean of the runs'
        ``p`` from ``t`` to the next row's ``t``), up to the longest horizon.
    """
    recs = []
    for (obj, k), g in runs.groupby(["objective", by], sort=True):
        horizon = float(g["horizon_s"].max())
        grid = np.unique(np.concatenate([np.minimum(t, horizon) for t, _ in g["steps"]]
                                        + [np.array([horizon])]))
        mean = np.mean([step_values(t, p, grid) for t, p in g["steps"]], axis=0)
        recs += [{"objective": obj, by: k, "t": float(t), "p_mean": float(v)}
                 for t, v in zip(grid, mean, strict=True)]
    return pd.DataFrame(recs, columns=["objective", by, "t", "p_mean"])
