"""The spread-rate sweep section: FO success against the spread rate on independent fire-centre sets."""

from __future__ import annotations

from collections.abc import Sequence

import pandas as pd

from analysis.campaign import Task, make_task
from analysis.report import to_markdown
from analysis.stats import wilson
from instances import generators

from ..constants import FIRES, MISSION, SWEEP_METHODS, TEAMS
from ..frames import order, sort_rows
from ..section import Page, Section, Study
from ..tasks import method_options

#: The spread-rate sweep (FO) on independent fire-centre sets, and the calibration on it.
SWEEP_RATES = (0.05, 0.06, 0.07, 0.075, 0.08, 0.09)
CAL_SETS = (11, 12, 13)


def sweep_tasks(runs: int, *, rates: Sequence[float] = SWEEP_RATES,
                sets: Sequence[int] = CAL_SETS, methods: Sequence[str] = SWEEP_METHODS,
                fires: Sequence[int] = FIRES) -> list[Task]:
    """FO missions per spread rate on independent fire-centre sets; group ``sweep-set<s>-r<rate>-<team>-<n>``."""
    tasks = []
    for s_ in sets:
        for r in rates:
            for team in TEAMS:
                for n in fires:
                    for k in range(runs):
                        inst = generators.paper(n, team, run=k, set_seed=s_, spread_rate=r)
                        for m in methods:
                            tasks.append(make_task(inst, m, kind="mission", seed=k,
                                                   group=f"sweep-set{s_}-r{r:g}-{team}-{n}",
                                                   observability="full",
                                                   options=method_options(m, inst.n_uavs),
                                                   mission=MISSION["FO"]))
    return tasks


_SWEEP = r"^sweep-set(\d+)-r([\d.]+)-(homogeneous|heterogeneous)-(\d+)$"


def sweep_rows(df: pd.DataFrame) -> pd.DataFrame:
    """The sweep's missions, with ``set``, ``spread_rate``, ``team`` and ``nf`` read from the group."""
    groups = df["instance_group"].astype(str)
    sw = df[groups.str.match(_SWEEP)].copy()
    if sw.empty:
        return sw
    parts = sw["instance_group"].str.extract(_SWEEP)
    sw["set"], sw["spread_rate"] = parts[0].astype(int), parts[1].astype(float)
    sw["team"], sw["nf"] = parts[2], parts[3].astype(int)
    return sw


def sweep_table(df: pd.DataFrame) -> pd.DataFrame:
    """FO success rate per (team, fires, method, spread rate), pooled over the fire-centre sets, with Wilson 95 %."""
    sw = sweep_rows(df)
    if sw.empty:
        return pd.DataFrame()
    rows = []
    for (team, n, m, r), g in sw.groupby(["team", "nf", "method", "spread_rate"], sort=True):
        k = int(g["ok"].sum())
        lo, hi = wilson(k, len(g))
        rows.append({"team": team, "n_fires": int(n), "method": m, "spread_rate": float(r),
                     "sets": int(g["set"].nunique()), "runs": len(g),
                     "success_pct": 100.0 * k / len(g), "ci95_low": lo, "ci95_high": hi})
    out = pd.DataFrame(rows)
    return sort_rows(out, ["team", "n_fires", "method", "spread_rate"])


def sweep_convergence(df: pd.DataFrame) -> pd.DataFrame:
    """Convergence % of the FO sweep missions (one planner call each) per method, spread rate and fires.

    Both teams and every fire-centre set pooled; same definition as the
    convergence table (within the cap, deadlock removal not counted).
    """
    sw = sweep_rows(df)
    if sw.empty:
        return pd.DataFrame()
    sw = sw[sw["converged"].notna()]
    rows = []
    for (m, r, n), g in sw.groupby(["method", "spread_rate", "nf"], sort=True):
        rows.append({"method": m, "spread_rate": float(r), "n_fires": int(n), "runs": len(g),
                     "converged_pct": 100.0 * float(g["converged"].astype(bool).mean())})
    return pd.DataFrame(rows)


def write(page: Page) -> list[str]:
    """``paper_sweep.csv``, the figure, the success table and the sweep's convergence."""
    sw = sweep_table(page.df)
    if sw.empty:
        return []
    page.csv(sw, "paper_sweep.csv")

    def draw() -> object:
        from analysis.plots.plot_cell_grid import plot_cell_grid
        from analysis.plots.plot_success_sweep import plot_success_sweep

        return plot_cell_grid(sw, lambda sub, ax, title: plot_success_sweep(sub, ax, title=title),
                              suptitle="FO success rate against the spread rate (95% Wilson bands, "
                                       "sets pooled)")

    page.figure("paper_sweep.png", draw, dpi=100)
    pv = sw.assign(cell=sw["success_pct"].map(lambda x: f"{x:.0f}") + " (" +
                   sw["ci95_low"].map(lambda x: f"{x:.0f}") + "-" +
                   sw["ci95_high"].map(lambda x: f"{x:.0f}") + ")")
    pv = pv.pivot_table(index=["team", "n_fires", "method"], columns="spread_rate", values="cell",
                        aggfunc="first").reset_index()
    pv.columns = [f"{c:g} m/s" if isinstance(c, float) else str(c) for c in pv.columns]
    pv = order(pv)
    runs = int(sw["runs"].min())
    return ["## Success rate against the spread rate (the primary comparison)", "",
            f"FO success % (95% Wilson interval) per method and cell at each spread rate, "
            f"{runs} missions per point ({int(sw['sets'].max())} independent fire-centre sets "
            f"({', '.join(str(x) for x in CAL_SETS)}) pooled, the runs of the calibration). Since "
            "the rate is not published and success at 25 fires swings from about 100% to a few "
            "per cent over this range, a method comparison is read along the whole curve, not at "
            "one rate; the single-rate tables above stay as the reproduction.", "",
            "![spread-rate sweep](paper_sweep.png)", "", to_markdown(pv, 0), ""] + _convergence(page)


def _convergence(page: Page) -> list[str]:
    """``paper_sweep_convergence.csv`` and its table."""
    t = sweep_convergence(page.df)
    if t.empty:
        return []
    page.csv(t, "paper_sweep_convergence.csv")
    pv = t.pivot_table(index=["method", "n_fires"], columns="spread_rate",
                       values="converged_pct").reset_index()
    pv.columns = [f"{c:g} m/s" if isinstance(c, float) else str(c) for c in pv.columns]
    return ["Convergence (%) of the same FO sweep missions (one planner call each; within the "
            "cap, deadlock removal not counted), both teams and the three sets pooled, per fire "
            "count: does the baseline's convergence fall with the number of fires at some rate?",
            "", to_markdown(pv, 0), ""]


def sizes(study: Study) -> dict[str, int]:
    """Runs per cell and fire-centre set of the sweep: ``2 runs // 10``."""
    return {"sweep": max(2 * study.runs // 10, 1)}


def tasks(study: Study) -> list[Task]:
    """The sweep's missions (of the methods among :data:`SWEEP_METHODS`), at the sweep's rates."""
    sweep_m = [m for m in SWEEP_METHODS if m in study.methods]
    if study.counts["sweep"] <= 0 or not sweep_m:
        return []
    return sweep_tasks(study.counts["sweep"], methods=sweep_m)


SECTION = Section("sweep", write, tasks, sizes)
