"""The scalability section (paper Figure ``fig_ratio_failure_diff_QRVEL``): failure against fires per UAV, with the optimal ceiling."""

from __future__ import annotations

from collections.abc import Iterator, Sequence

import numpy as np
import pandas as pd

from analysis.campaign import Task, make_task
from analysis.report import to_markdown
from instances import Instance, generators

from ..constants import METHODS
from ..frames import span
from ..section import Page, Section, Study
from ..tasks import spread_rate_of

SCAL_RATIOS = (1, 2, 3, 4, 5, 6, 7, 8, 9, 10)
SCAL_QUENCH = (15.0, 20.0, 25.0, 30.0)
SCAL_SPEED = (15.0, 20.0, 25.0, 30.0)
#: The planners of the figure: CREDS and the paper's baseline.
SCAL_METHODS = ("creds", "baseline")
#: The columns of :func:`scalability_table` from the exact runs and static plans.
EXACT_COLUMNS = ("exact_instances", "proven", "creds_lost_pct", "baseline_lost_pct",
                 "optimal_failure_pct", "optimal_lost_pct", "optimal_failure_found_pct",
                 "optimal_lost_found_pct", "exact_median_s")


def scalability_instances(runs: int, *, spread_rate: float | None = None, set_seed: int = 1,
                          ratios: Sequence[int] = SCAL_RATIOS,
                          quench_rates: Sequence[float] = SCAL_QUENCH,
                          speeds: Sequence[float] = SCAL_SPEED) -> Iterator[tuple[str, int, Instance]]:
    """The scalability grid's instances: ``(group, run, instance)``, group ``scal-v<speed>-q<quench>``.

    A homogeneous 5-UAV team at ``5 x ratio`` fires, the quench rates at
    20 m/s and the speeds at 20 m^2/s. Fire centres come from ``set_seed=1``
    (the main study uses set 0), so no scalability run coincides with a study run.
    """
    sr = spread_rate_of(spread_rate)
    configs = sorted({(20.0, q) for q in quench_rates} | {(v, 20.0) for v in speeds})
    for v, q in configs:
        for ratio in ratios:
            for k in range(runs):
                yield (f"scal-v{v:g}-q{q:g}", k,
                       generators.paper(5 * ratio, "homogeneous", run=k, set_seed=set_seed,
                                        spread_rate=sr, speed=v, quench_rate=q))


def _options(method: str, inst: Instance) -> dict[str, int]:
    """Planner options of a scalability run: the growing cap for CREDS and the baseline."""
    return {"max_iter": scalability_cap(inst.n_uavs, inst.n_fires)} if method in METHODS else {}


def scalability_tasks(runs: int, *, spread_rate: float | None = None, set_seed: int = 1,
                      methods: Sequence[str] = SCAL_METHODS, ratios: Sequence[int] = SCAL_RATIOS,
                      quench_rates: Sequence[float] = SCAL_QUENCH,
                      speeds: Sequence[float] = SCAL_SPEED) -> list[Task]:
    """FO missions of every ``methods`` on the grid's instances (:func:`scalability_instances`).

    The iteration cap of CREDS and the baseline grows with the fires per UAV
    (:func:`scalability_cap`): each consensus iteration adds at most one task
    per UAV, so the main study's fixed ``3 m`` cuts bundles short from about
    6 fires per UAV on, and "not converged" there measured the cap, not the
    planner.
    """
    return [make_task(inst, m, kind="mission", seed=k, group=group, observability="full",
                      options=_options(m, inst))
            for group, k, inst in scalability_instances(runs, spread_rate=spread_rate,
                                                        set_seed=set_seed, ratios=ratios,
                                                        quench_rates=quench_rates, speeds=speeds)
            for m in methods]


def scalability_exact_tasks(runs: int, method: str, time_limit: float, *,
                            spread_rate: float | None = None, set_seed: int = 1,
                            methods: Sequence[str] = SCAL_METHODS,
                            ratios: Sequence[int] = SCAL_RATIOS,
                            quench_rates: Sequence[float] = SCAL_QUENCH,
                            speeds: Sequence[float] = SCAL_SPEED) -> list[Task]:
    """The exact solve and the static plans of ``methods`` of the grid's first ``runs`` runs per point.

    All static (``kind="solve"``, the instance at ``t = 0``): the exact run
    (``method`` with ``time_limit`` seconds, group
    ``scal-exact-v<speed>-q<quench>``) and each heuristic's plan with its
    mission's options and seed (group ``scal-static-...``). Under FO without
    pop-up fires a mission executes its initial plan unchanged, so the static
    plan is the mission's plan and counts the fires it would save if the
    mission went on after the first loss; the instance's static optimum is the
    best any planner can reach. The section joins them to the missions by instance.
    """
    tasks = []
    for group, k, inst in scalability_instances(runs, spread_rate=spread_rate, set_seed=set_seed,
                                                ratios=ratios, quench_rates=quench_rates,
                                                speeds=speeds):
        tail = group.removeprefix("scal-")
        # the ceiling needs the count alone: routes stops once it is proven
        exact_options = {"count_only": True} if method == "routes" else {}
        tasks.append(make_task(inst, method, kind="solve", seed=0, group=f"scal-exact-{tail}",
                               time_limit=time_limit, options=exact_options))
        tasks += [make_task(inst, m, kind="solve", seed=k, group=f"scal-static-{tail}",
                            options=_options(m, inst)) for m in methods]
    return tasks


def scalability_cap(n_uavs: int, n_fires: int) -> int:
    """Iteration cap of a scalability mission: ``max(3 m, 3 ceil(n / m))``.

    ``3 m`` (the paper's cap) up to 3 fires per UAV, then three iterations per
    task a UAV's bundle may need to hold (each iteration adds at most one).
    """
    return max(3 * int(n_uavs), 3 * -(-int(n_fires) // int(n_uavs)))


#: A point of the figure.
KEYS = ["speed", "quench_rate", "ratio"]
#: Group of a scalability run: ``scal-v<speed>-q<quench>`` (missions), ``scal-exact-...`` or
#: ``scal-static-...`` (:func:`scalability_exact_tasks`).
GROUP = r"^scal-(exact-|static-)?v([\d.]+)-q([\d.]+)$"


def scalability_by_instance(df: pd.DataFrame) -> pd.DataFrame:
    """One row per scalability instance: its point, the missions and static plans, the exact run.

    Columns ``instance_hash``, ``speed``, ``quench_rate``, ``ratio``,
    ``n_fires``; per method of :data:`SCAL_METHODS` ``<m>_ok`` (1.0 when its
    FO mission quenched every fire) and ``<m>_plan`` (the fires its static
    plan saves), and ``creds_converged``; from the exact run (failed runs
    left out) ``exact_mitigated`` (the fires of the best plan found,
    re-scored), ``exact_bound`` (the proven upper bound on the count,
    ``n_fires`` when the run gave none), ``exact_status`` and
    ``exact_runtime_s``. ``NaN`` where a run is not stored; empty without
    scalability runs.
    """
    g = df["instance_group"].astype(str).str.extract(GROUP)
    g = g[g[1].notna()]
    if not len(g):
        return pd.DataFrame()
    d = df.loc[g.index].assign(speed=g[1].astype(float), quench_rate=g[2].astype(float),
                               part=g[0].fillna("mission-"))
    d["ratio"] = d["n_fires"] / d["n_uavs"]
    d = d[d["kind"] == np.where(d["part"] == "mission-", "mission", "solve")]
    out = d.drop_duplicates("instance_hash").set_index("instance_hash")[[*KEYS, "n_fires"]]

    def runs(part: str, method: str | None = None) -> pd.DataFrame:
        r = d[(d["part"] == part) & ((d["method"] == method) if method else True)]
        return r.drop_duplicates("instance_hash", keep="last").set_index("instance_hash")

    for m in SCAL_METHODS:
        mm, st = runs("mission-", m), runs("static-", m)
        out[f"{m}_ok"] = mm["ok"].astype(float)
        out[f"{m}_plan"] = st.loc[st["status"] != "error", "mitigated"].astype(float)
        if m == "creds":
            out["creds_converged"] = mm["converged"].astype("boolean").astype(float)
    ex = runs("exact-")
    ex = ex[ex["status"] != "error"]
    out["exact_mitigated"] = ex["mitigated"].astype(float)
    bound = ex["bound_mitigated"].astype(float).fillna(ex["n_fires"].astype(float))
    out["exact_bound"] = np.minimum(np.floor(bound + 1e-9), ex["n_fires"])
    out["exact_status"] = ex["status"]
    out["exact_runtime_s"] = ex["runtime_s"].astype(float)
    return out.reset_index()


def _lost(saved: pd.Series, n: pd.Series) -> float:
    """Mean % of the fires not saved (``NaN`` without rows)."""
    return 100.0 * float(((n - saved) / n).mean()) if len(saved) else float("nan")


def scalability_table(df: pd.DataFrame) -> pd.DataFrame:
    """Per (speed, quench rate, fires-per-UAV ratio): CREDS', the baseline's and the optimum's failure.

    From the missions: ``runs``, ``failure_pct`` (% of CREDS' FO missions
    not quenching every fire) and ``converged_pct``; ``baseline_runs`` and
    ``baseline_failure_pct``. With the exact runs and static plans
    (:func:`scalability_exact_tasks`), on their instances:
    ``creds_lost_pct`` and ``baseline_lost_pct`` (mean % of the fires their
    plan does not save), ``exact_instances``, ``proven`` (count proven: the
    best plan found saves as many fires as the bound allows),
    ``optimal_failure_pct`` (% of instances on which no plan saves every
    fire) and ``optimal_lost_pct`` (mean % of the fires no plan saves), both
    from the proven bound (the least any planner can reach: exact where every
    instance is proven, else a lower bound), ``optimal_failure_found_pct`` and
    ``optimal_lost_found_pct`` from the best plans found (the other end of
    the band) and ``exact_median_s``. Columns of a part without runs are
    left out; empty without runs.
    """
    inst = scalability_by_instance(df)
    if not len(inst):
        return pd.DataFrame()
    rows = []
    for key, g in inst.groupby(KEYS):
        c, b = g[g["creds_ok"].notna()], g[g["baseline_ok"].notna()]
        e = g[g["exact_mitigated"].notna()]
        cp, bp = e[e["creds_plan"].notna()], e[e["baseline_plan"].notna()]
        rows.append({
            **dict(zip(KEYS, key, strict=True)),
            "runs": len(c), "failure_pct": 100.0 * (1 - c["creds_ok"].mean()),
            "converged_pct": 100.0 * c["creds_converged"].mean(),
            "baseline_runs": len(b), "baseline_failure_pct": 100.0 * (1 - b["baseline_ok"].mean()),
            "exact_instances": len(e), "proven": int((e["exact_bound"] <= e["exact_mitigated"]).sum()),
            "creds_lost_pct": _lost(cp["creds_plan"], cp["n_fires"]),
            "baseline_lost_pct": _lost(bp["baseline_plan"], bp["n_fires"]),
            "optimal_failure_pct": 100.0 * (e["exact_bound"] < e["n_fires"]).mean(),
            "optimal_lost_pct": _lost(e["exact_bound"], e["n_fires"]),
            "optimal_failure_found_pct": 100.0 * (e["exact_mitigated"] < e["n_fires"]).mean(),
            "optimal_lost_found_pct": _lost(e["exact_mitigated"], e["n_fires"]),
            "exact_median_s": float(e["exact_runtime_s"].median())})
    t = pd.DataFrame(rows)
    if not t["baseline_runs"].any():  # a part without runs stored: no columns
        t = t.drop(columns=["baseline_runs", "baseline_failure_pct"])
    if not t["exact_instances"].any():
        t = t.drop(columns=list(EXACT_COLUMNS))
    return t


#: The part of the exact runs in the study's run counts (``--exact-scal-runs``).
EXACT_PART = "scalability exact"


def sizes(study: Study) -> dict[str, int]:
    """Runs per point of the figure: ``--scal-runs``, and with ``--exact`` as many exact runs.

    :func:`~analysis.paper.grid` takes fewer from ``--exact-scal-runs``.
    """
    out = {"scalability": study.scal_runs}
    if study.exact and study.scal_runs > 0:
        out[EXACT_PART] = study.scal_runs
    return out


def tasks(study: Study) -> list[Task]:
    """The figure's missions (none with ``--scal-runs 0``); with ``--exact``, the exact runs and static plans.

    The exact part covers the first ``study.counts["scalability exact"]``
    runs per point (at most ``--scal-runs``).
    """
    if study.scal_runs <= 0:
        return []
    out = scalability_tasks(study.scal_runs, spread_rate=study.spread_rate)
    k = min(study.counts.get(EXACT_PART, 0), study.scal_runs)
    if study.exact and k > 0:
        out += scalability_exact_tasks(k, study.exact, study.exact_time_limit,
                                       spread_rate=study.spread_rate)
    return out


def _by_ratio(scal: pd.DataFrame, values: str) -> pd.DataFrame:
    """``values`` per (speed, quench rate), one column per ratio."""
    t = scal.pivot_table(index=["speed", "quench_rate"], columns="ratio", values=values,
                         aggfunc="first").reset_index()
    t.columns = [str(x) if not isinstance(x, float) else f"ratio {x:g}" for x in t.columns]
    return t


def _pct(x: float) -> str:
    """A percentage as a whole number, ``-`` for none."""
    return "-" if x != x else f"{x:.0f}"


def _optimum(lo: float, hi: float) -> str:
    """The optimum's % (``lo``, from the bound) or its band up to ``hi`` (the best plans found)."""
    return _pct(lo) if _pct(lo) == _pct(hi) else f"{_pct(lo)}-{_pct(hi)}"


def _cells(scal: pd.DataFrame, cols: Sequence[str], optimal: str | None) -> pd.DataFrame:
    """Per (speed, quench rate) and ratio: ``cols`` then the optimum of column ``optimal``, joined by `` / ``."""
    parts = [scal[c].map(_pct) for c in cols if c in scal]
    if optimal is not None and optimal in scal:
        parts.append(pd.Series([_optimum(lo, hi) for lo, hi in
                                zip(scal[optimal], scal[optimal.replace("_pct", "_found_pct")],
                                    strict=True)], index=scal.index))
    cell = parts[0].str.cat(parts[1:], sep=" / ") if len(parts) > 1 else parts[0]
    return _by_ratio(scal.assign(cell=cell), "cell")


def _exact_lines(page: Page, scal: pd.DataFrame) -> list[str]:
    """The optimum's prose and tables: fires not saved and the proven counts per point."""
    if "exact_instances" not in scal:
        return []
    ex = page.df[page.df["instance_group"].astype(str).str.startswith("scal-exact-")]
    method = ", ".join(f"`{m}`" for m in sorted(ex["method"].unique()))
    limits = ", ".join(f"{t:g}" for t in sorted(set(ex["time_limit"].dropna())))
    total, proven = int(scal["exact_instances"].sum()), int(scal["proven"].sum())
    counts = scal.assign(cell=[f"{p}/{n}" for p, n in zip(scal["proven"], scal["exact_instances"],
                                                          strict=True)])
    return [
        "**The optimal ceiling.** Under FO a mission is one plan made at t = 0 with every "
        "fire known (no event adds knowledge, so the plan is executed unchanged), so the "
        "static optimum of each instance is the best any planner could achieve: its failure "
        f"is the least possible. Every instance of the first {span(scal['exact_instances'].describe())} "
        f"runs per point is solved by {method} (time limit {limits} s per instance, the "
        "heuristics' plans as its start) and its count is proven on "
        f"**{proven} of {total} instances**. Where the count is not proven the proven "
        "bound is used, so the optimum's figure is a lower bound on the least failure; the "
        "cell then gives the band up to the best plan found (`lo-hi`; dotted band in the "
        "figure). CREDS' and the baseline's static plans on the same instances (their "
        "missions' plans, counted as if the mission went on after the first loss) give their "
        "share of fires not saved."
        + (" The failure table's CREDS and baseline columns are over all their missions per "
           "point, the optimum's over the solved instances only."
           if (scal["exact_instances"] < scal["runs"]).any() else ""), "",
        "Fires not saved (%), mean over the instances: CREDS / baseline / optimum:", "",
        to_markdown(_cells(scal, ["creds_lost_pct", "baseline_lost_pct"], "optimal_lost_pct"), 0), "",
        "Instances with the count proven / instances solved, per point:", "",
        to_markdown(_by_ratio(counts, "cell"), 0), ""]


def write(page: Page) -> list[str]:
    """``paper_scalability.csv``, the figure, the failure, optimum and convergence tables."""
    scal = page.cached("scalability", scalability_table)
    page.csv(scal, "paper_scalability.csv")
    if not len(scal):
        return []

    def draw() -> object:
        from analysis.plots.plot_scalability import plot_scalability

        return plot_scalability(scal)

    page.figure("paper_scalability.png", draw, dpi=110)
    who = "CREDS" + (" / baseline" if "baseline_failure_pct" in scal else "")
    who += " / optimum" if "optimal_failure_pct" in scal else ""
    lines = ["## Scalability — paper Figure `fig_ratio_failure_diff_QRVEL`", "",
             "Failure (%: missions not quenching every fire) of CREDS and the baseline, "
             "homogeneous 5-UAV team, FO, per fires-per-UAV ratio, "
             f"{span(scal['runs'].describe())} missions per point (fire centres of set 1, so "
             "no point repeats a study run). The paper publishes this only as a figure (no "
             "numbers), so no difference is computed.", "",
             f"Failure (%), {who}:", "",
             to_markdown(_cells(scal, ["failure_pct", "baseline_failure_pct"],
                                "optimal_failure_pct"), 0), "",
             *_exact_lines(page, scal),
             "![scalability](paper_scalability.png)", ""]
    if "converged_pct" in scal:
        lines += ["Convergence (%) of CREDS in the same scalability missions (one planner call "
                  "each; converged within the cap max(3m, 3 ceil(n/m)), which grows with "
                  "the fires per UAV (`scalability_cap`); deadlock removal not counted):", "",
                  to_markdown(_by_ratio(scal, "converged_pct"), 0), ""]
    return lines


SECTION = Section("scalability", write, tasks, sizes)
