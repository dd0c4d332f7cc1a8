"""Ranking of run settings: performance profiles (Dolan and Moré 2002) and paired tests.

Every view here reads the static solves (``kind == "solve"``) of a frame of
stored runs (:func:`analysis.report.load`) and compares the **run
settings** named by one column (``by``: the method, or the report's setting
label), per objective.

**Best-known value** of an instance (:func:`best_known`): the
lexicographically best (most fires mitigated, then least figure) of every
stored static plan of the instance and objective (any setting, seed or
observability) and of its proven optimum and best-known value from the
references (:func:`analysis.gaps.with_gaps`, shipped ``best.csv`` files
included).

**Solved** (:func:`run_measures`): a run *solves* its instance when its plan
reaches the best-known value, i.e. mitigates as many fires and its figure is
within the relative tolerance :data:`SOLVED_RTOL` of the best-known figure
(:func:`instances.objectives.rel_gap`). Heuristics and exact methods are
judged alike, on the evaluator's figures of the plan; a proof of optimality
is not needed, and a failed run solves nothing.

**Performance profiles** (E. D. Dolan, J. J. Moré, *Benchmarking
optimization software with performance profiles*, Math. Programming 91,
2002): over the instances **every** compared setting ran on,

* time profile (:func:`time_profile`): ``rho_s(tau)`` = share of the
  instances that setting ``s`` solves with ``t_s / t_best <= tau``, ``t_best``
  the least runtime of a solving run on the instance (``inf`` ratio when
  unsolved; runtimes below :data:`TIME_FLOOR_S` count as it);
* value profile (:func:`value_profile`): share of the instances whose plan
  is within a relative gap ``g`` of the best-known value
  (``(figure - best) / best``); a plan mitigating fewer fires than the best
  is within no ``g`` (infinite gap), and gaps within :data:`SOLVED_RTOL`
  count as 0, so the share at ``g = 0`` is the share solved.

Seeds: each instance counts once; the runs of a setting on one instance
over several seeds each count ``1 / k`` of it (the share is averaged over
seeds), so a single seed gives the textbook definition.

**Paired tests** (:func:`paired_tests`): each pair of settings on the
instances both ran, exact McNemar on success (every fire mitigated) and
Wilcoxon signed-rank on the figure (the area, for the canonical objective)
where both mitigate as many fires, with Holm's adjustment over the pairs.
"""

from __future__ import annotations

import itertools
import math
from typing import Any

import numpy as np
import pandas as pd

from instances import objectives

from .stats import holm, mcnemar_exact, wilcoxon_paired

#: Relative tolerance under which a plan reaches the best-known value (is "solved").
SOLVED_RTOL = 1e-6

#: Runtimes (s) below this count as it in time ratios: below a millisecond the timer and the
#: process's jitter decide, and a zero time would make every other ratio infinite.
TIME_FLOOR_S = 1e-3

#: The problem a run belongs to: an instance under an objective.
PROBLEM = ["instance_hash", "objective"]


def solves(df: pd.DataFrame) -> pd.DataFrame:
    """The static solves of ``df`` (failed ones included: they solve nothing)."""
    return df[df["kind"] == "solve"]


def best_known(df: pd.DataFrame) -> pd.DataFrame:
    """The best-known value of each instance and objective (module docstring).

    Returns
    -------
    DataFrame
        Indexed by ``(instance_hash, objective)``, columns ``best_mitigated``,
        ``best_figure`` and ``proven`` (the value ties a proven optimum of the
        references, within :data:`SOLVED_RTOL`).
    """
    cols = [*PROBLEM, "best_mitigated", "best_figure", "proven"]
    ok = solves(df)
    ok = ok[(ok["status"] != "error") & ok["mitigated"].notna()]
    keys = ok[PROBLEM].astype(str)
    parts = [keys.assign(m=ok["mitigated"].astype(float), v=figures(ok), ref="")]
    for pre in ("opt", "best"):
        if f"{pre}_mitigated" in ok.columns:
            parts.append(keys.assign(m=ok[f"{pre}_mitigated"].astype(float),
                                     v=ok[f"{pre}_value"].astype(float), ref=pre))
    cand = pd.concat(parts, ignore_index=True).dropna(subset=["m", "v"])
    if cand.empty:
        return pd.DataFrame(columns=cols).set_index(PROBLEM)
    cand["neg_m"] = -cand["m"]
    best = cand.sort_values([*PROBLEM, "neg_m", "v"]).drop_duplicates(PROBLEM).set_index(PROBLEM)
    opt = cand[cand["ref"] == "opt"].drop_duplicates(PROBLEM).set_index(PROBLEM)
    out = pd.DataFrame({"best_mitigated": best["m"], "best_figure": best["v"]})
    om, ov = opt["m"].reindex(out.index), opt["v"].reindex(out.index)
    out["proven"] = [bool(m == bm and abs(objectives.rel_gap(bv, v)) <= SOLVED_RTOL)
                     for m, v, bm, bv in zip(om, ov, out["best_mitigated"], out["best_figure"],
                                             strict=True)]
    return out.sort_index()


def figures(runs: pd.DataFrame) -> np.ndarray:
    """Each run's figure of its own objective (``nan`` where missing)."""
    fig = np.full(len(runs), math.nan)
    objs = runs["objective"].astype(str)
    for obj in objs.unique():
        at = (objs == obj).to_numpy()
        if obj in runs.columns:
            fig[at] = pd.to_numeric(runs.loc[at, obj], errors="coerce").to_numpy(dtype=float)
    return fig


def one_setting_per_method(df: pd.DataFrame, by: str = "method") -> tuple[pd.DataFrame, dict[str, str]]:
    """The runs of one setting per method: the setting with the most instances.

    Ties go to the setting with the most runs, then to full observability,
    then to default options, then to the label's order. With ``by ==
    "method"`` nothing is left out.

    Returns
    -------
    runs : DataFrame
        The rows of ``df`` of the chosen settings.
    chosen : dict
        Method to its chosen setting.
    """
    if df.empty:
        return df, {}
    chosen: dict[str, str] = {}
    for m, g in df.groupby("method", sort=True):
        per = g.groupby(by, sort=True)
        stats = pd.DataFrame({"instances": per["instance_hash"].nunique(), "runs": per.size()})
        full = (per["observability"].first() == "full") if "observability" in g.columns else None
        plain = (per["options"].first().fillna("") == "") if "options" in g.columns else None

        def key(k: Any, stats: pd.DataFrame = stats, full: Any = full, plain: Any = plain) -> tuple[Any, ...]:
            return (-int(stats.loc[k, "instances"]), -int(stats.loc[k, "runs"]),
                    not (full is None or bool(full[k])), not (plain is None or bool(plain[k])), str(k))

        chosen[str(m)] = str(min(stats.index, key=key))
    return df[df[by].astype(str).isin(set(chosen.values()))], chosen


def run_gap(mitigated: Any, figure: Any, best_mitigated: float, best_figure: float,
            rtol: float = SOLVED_RTOL) -> float:
    """The value profile's gap of one plan to the best-known value.

    ``inf`` when the plan mitigates fewer fires than the best (or has no
    figure), else ``max(0, (figure - best) / best)``
    (:func:`instances.objectives.rel_gap`), with gaps within ``rtol`` set to 0.
    """
    if mitigated is None or figure is None or math.isnan(float(mitigated)) or math.isnan(float(figure)):
        return math.inf
    if float(mitigated) < best_mitigated:
        return math.inf
    if float(mitigated) > best_mitigated:  # better than the best known: only if it is not in the store
        return 0.0
    g = objectives.rel_gap(float(figure), best_figure)
    return 0.0 if g <= rtol else float(g)


def run_measures(df: pd.DataFrame, by: str = "method", *, rtol: float = SOLVED_RTOL,
                 time_floor: float = TIME_FLOOR_S) -> pd.DataFrame:
    """Per static solve: its setting, instance, seed, runtime, gap to the best-known value, solved.

    Parameters
    ----------
    df : DataFrame
        Stored runs with their gap columns (:func:`analysis.report.load`).
    by : str
        The column naming the setting of a run.
    rtol : float
        Relative tolerance of "solved" (:data:`SOLVED_RTOL`).
    time_floor : float
        Runtimes below it count as it (:data:`TIME_FLOOR_S`).

    Returns
    -------
    DataFrame
        Columns ``by``, ``instance_hash``, ``instance_name``, ``objective``,
        ``seed``, ``status``, ``runtime_s`` (floored; ``inf`` for a failed run),
        ``gap`` (:func:`run_gap`), ``solved`` (``gap == 0``), ``best_mitigated``
        and ``best_figure``.
    """
    s = solves(df)
    best = best_known(df)
    key = pd.MultiIndex.from_arrays([s["instance_hash"], s["objective"].astype(str)])
    bm = best["best_mitigated"].reindex(key).to_numpy(dtype=float)
    bv = best["best_figure"].reindex(key).to_numpy(dtype=float)
    fig = figures(s)
    failed = (s["status"] == "error").to_numpy()
    mit = pd.to_numeric(s["mitigated"], errors="coerce").to_numpy(dtype=float)
    gap = [math.inf if f or b != b else run_gap(m, v, b, r, rtol)
           for f, m, v, b, r in zip(failed, mit, fig, bm, bv, strict=True)]
    rt = pd.to_numeric(s["runtime_s"], errors="coerce").to_numpy(dtype=float)
    rt = np.where(failed | np.isnan(rt), math.inf, np.maximum(rt, time_floor))
    names = s["instance_name"] if "instance_name" in s.columns else pd.Series("", index=s.index)
    out = pd.DataFrame({by: s[by].to_numpy(), "instance_hash": s["instance_hash"].to_numpy(),
                        "instance_name": names.to_numpy(),
                        "objective": s["objective"].astype(str).to_numpy(),
                        "seed": s["seed"].to_numpy(), "status": s["status"].to_numpy(),
                        "runtime_s": rt, "gap": np.asarray(gap, dtype=float),
                        "best_mitigated": bm, "best_figure": bv})
    out.insert(8, "solved", out["gap"] == 0.0)
    return out


def common_runs(runs: pd.DataFrame, by: str) -> dict[str, pd.DataFrame]:
    """Per objective, the runs on the instances every setting of that objective ran on.

    Objectives with fewer than two settings, or whose settings share no
    instance, are left out. Each run gets a weight ``w = 1 / k`` (``k`` runs
    of its setting on its instance: seeds).
    """
    out: dict[str, pd.DataFrame] = {}
    for obj, g in runs.groupby("objective", sort=True):
        settings = sorted(g[by].unique())
        if len(settings) < 2:
            continue
        common = set.intersection(*(set(g.loc[g[by] == s, "instance_hash"]) for s in settings))
        if not common:
            continue
        g = g[g["instance_hash"].isin(common)].copy()
        g["w"] = 1.0 / g.groupby([by, "instance_hash"])["gap"].transform("size")
        out[str(obj)] = g
    return out


def _curve(g: pd.DataFrame, by: str, col: str, first: float) -> pd.DataFrame:
    """The profile of column ``col`` of the weighted runs ``g``: share with ``col <= x`` per setting.

    Each setting's step function at its own breakpoints: ``first`` and each
    finite value of its runs (the share is constant in between).
    """
    n = g["instance_hash"].nunique()
    recs = []
    for s, gs in g.groupby(by, sort=True):
        v, w = gs[col].to_numpy(dtype=float), gs["w"].to_numpy(dtype=float)
        order = np.argsort(v, kind="stable")
        below = np.concatenate([[0.0], np.cumsum(w[order])])  # weight of the i smallest values
        xs = np.unique(np.append(v[np.isfinite(v)], first))
        share = below[np.searchsorted(v[order], xs, side="right")] / n
        recs += [{by: s, "x": float(x), "share": float(y), "instances": n}
                 for x, y in zip(xs, share, strict=True)]
    return pd.DataFrame(recs)


def time_profile(runs: pd.DataFrame, by: str = "method") -> pd.DataFrame:
    """The time performance profile of the settings of ``runs`` (:func:`run_measures`).

    Returns
    -------
    DataFrame
        One row per objective, setting and breakpoint ``tau`` (1 and every
        finite ratio of the setting): ``objective``, ``by``, ``tau``, ``log2_tau``, ``share``
        (fraction of the instances solved within ``tau`` of the fastest
        solving run) and ``instances``. Empty when no objective has two
        settings sharing an instance.
    """
    parts = []
    for obj, g in common_runs(runs, by).items():
        fastest = g[g["solved"]].groupby("instance_hash")["runtime_s"].min()
        t_best = g["instance_hash"].map(fastest).astype(float)
        g = g.assign(ratio=np.where(g["solved"], g["runtime_s"] / t_best, math.inf))
        c = _curve(g, by, "ratio", 1.0).rename(columns={"x": "tau"})
        c.insert(0, "objective", obj)
        c["log2_tau"] = np.log2(c["tau"])
        parts.append(c)
    cols = ["objective", by, "tau", "log2_tau", "share", "instances"]
    return pd.concat(parts, ignore_index=True)[cols] if parts else pd.DataFrame(columns=cols)


def value_profile(runs: pd.DataFrame, by: str = "method") -> pd.DataFrame:
    """The value performance profile of the settings of ``runs`` (:func:`run_measures`).

    Returns
    -------
    DataFrame
        One row per objective, setting and breakpoint ``gap`` (0 and every
        finite gap of the setting): ``objective``, ``by``, ``gap`` (relative),
        ``gap_pct``, ``share`` (fraction of the instances whose plan is
        within ``gap`` of the best-known value) and ``instances``.
    """
    parts = []
    for obj, g in common_runs(runs, by).items():
        c = _curve(g, by, "gap", 0.0).rename(columns={"x": "gap"})
        c.insert(0, "objective", obj)
        c["gap_pct"] = 100.0 * c["gap"]
        parts.append(c)
    cols = ["objective", by, "gap", "gap_pct", "share", "instances"]
    return pd.concat(parts, ignore_index=True)[cols] if parts else pd.DataFrame(columns=cols)


def share_at(profile: pd.DataFrame, by: str, x_col: str, x: float) -> pd.Series:
    """The share of each (objective, setting) of a profile at ``x`` (the step function's value)."""
    p = profile[profile[x_col] <= x]
    return p.sort_values(x_col).groupby(["objective", by])["share"].last()


def profile_summary(tp: pd.DataFrame, vp: pd.DataFrame, by: str = "method") -> pd.DataFrame:
    """The readings of the two profiles per objective and setting.

    ``fastest %`` (time profile at ``tau = 1``: solved fastest), ``solved %``
    (its limit: solved at all), ``within 1 %`` and ``within 10 %`` (value
    profile at ``g = 0.01`` and ``0.1``).
    """
    if tp.empty:
        return pd.DataFrame(columns=["objective", by, "instances", "fastest %", "solved %",
                                     "within 1 %", "within 10 %"])
    inst = tp.groupby(["objective", by])["instances"].first()
    out = pd.DataFrame({"instances": inst,
                        "fastest %": 100.0 * share_at(tp, by, "tau", 1.0),
                        "solved %": 100.0 * tp.groupby(["objective", by])["share"].max(),
                        "within 1 %": 100.0 * share_at(vp, by, "gap", 0.01),
                        "within 10 %": 100.0 * share_at(vp, by, "gap", 0.1)})
    return out.reset_index()


def _per_instance(runs: pd.DataFrame, obj: str) -> pd.DataFrame:
    """A setting's outcome per instance: success on every seed, mean count and mean figure."""
    return runs.groupby("instance_hash").agg(ok=("ok", "all"), mitigated=("mitigated", "mean"),
                                             figure=(obj, "mean"))


def paired_tests(df: pd.DataFrame, by: str = "method") -> pd.DataFrame:
    """Every pair of settings on the instances both ran: exact McNemar and Wilcoxon, Holm-adjusted.

    Static solves, per objective. The unit is the instance: a setting run
    with several seeds on an instance succeeds there when it succeeds on
    every seed, and its count and figure are the means over its seeds.

    Returns
    -------
    DataFrame
        Per pair (``a`` < ``b`` by name): ``objective``, ``a``, ``b``,
        ``instances`` (both ran), ``success a %``, ``success b %``, ``a only``
        and ``b only`` (the discordant instances), ``p McNemar``, ``same
        count`` (instances where both mitigate as many fires), ``median a-b``
        (of the figure over those), ``p Wilcoxon``, and the Holm-adjusted
        ``p McNemar (Holm)`` and ``p Wilcoxon (Holm)`` (each test's family:
        every pair of the table). Empty with fewer than two settings.
    """
    s = solves(df)
    if "ok" not in s.columns:
        s = s.assign(ok=s["success"].fillna(False).astype(bool) & (s["status"] != "error"))
    s = s.assign(mitigated=s["mitigated"].where(s["status"] != "error").astype(float))
    recs = []
    for obj, g in s.groupby("objective", sort=True):
        obj = str(obj)
        g = g.assign(**{obj: g[obj].where(g["status"] != "error").astype(float)})
        per = {k: _per_instance(gk, obj) for k, gk in g.groupby(by, sort=True)}
        for a, b in itertools.combinations(sorted(per), 2):
            w = per[a].merge(per[b], left_index=True, right_index=True, suffixes=("_a", "_b"))
            if w.empty:
                continue
            oa, ob = w["ok_a"].astype(bool), w["ok_b"].astype(bool)
            t = mcnemar_exact(int((oa & ~ob).sum()), int((~oa & ob).sum()))
            same = w[w["mitigated_a"] == w["mitigated_b"]]
            wt = wilcoxon_paired(same["figure_a"], same["figure_b"])
            recs.append({"objective": obj, "a": a, "b": b, "instances": len(w),
                         "success a %": 100.0 * float(oa.mean()), "success b %": 100.0 * float(ob.mean()),
                         "a only": t.b, "b only": t.c, "p McNemar": t.p_value,
                         "same count": wt.n, "median a-b": wt.median_diff, "p Wilcoxon": wt.p_value})
    cols = ["objective", "a", "b", "instances", "success a %", "success b %", "a only", "b only",
            "p McNemar", "p McNemar (Holm)", "same count", "median a-b", "p Wilcoxon",
            "p Wilcoxon (Holm)"]
    out = pd.DataFrame(recs, columns=[c for c in cols if "Holm" not in c])
    if out.empty:
        return pd.DataFrame(columns=cols)
    out["p McNemar (Holm)"] = holm(out["p McNemar"].astype(float))
    out["p Wilcoxon (Holm)"] = holm(out["p Wilcoxon"].astype(float))
    return out[cols]
