"""The robustness section: planners that believe a wrong spread rate (FO)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pandas as pd

from analysis.campaign import Task, make_task
from analysis.report import to_markdown
from analysis.stats import wilson
from instances import generators

from ..constants import MISSION, SWEEP_METHODS, TEAMS
from ..frames import sort_rows
from ..section import Page, Section, Study
from ..tasks import method_options, spread_rate_of

#: Believed / true spread rate of the robustness study (FO).
BELIEF_FACTORS = (0.8, 0.9, 1.0, 1.1, 1.2)
BELIEF_FIRES = (20, 25)


def belief_tasks(runs: int, *, spread_rate: float | None = None, set_seed: int = 0,
                 factors: Sequence[float] = BELIEF_FACTORS, methods: Sequence[str] = SWEEP_METHODS,
                 fires: Sequence[int] = BELIEF_FIRES) -> list[Task]:
    """FO missions whose planner believes ``factor x`` the true spread rate; group ``belief-f<f>-<team>-<n>``."""
    sr = spread_rate_of(spread_rate)
    tasks = []
    for f in factors:
        for team in TEAMS:
            for n in fires:
                for k in range(runs):
                    inst = generators.paper(n, team, run=k, set_seed=set_seed, spread_rate=sr)
                    for m in methods:
                        tasks.append(make_task(
                            inst, m, kind="mission", seed=k, group=f"belief-f{f:g}-{team}-{n}",
                            observability="full", options=method_options(m, inst.n_uavs),
                            mission=dict(MISSION["FO"], belief_spread_rate=float(f) * sr)))
    return tasks


def belief_table(df: pd.DataFrame) -> pd.DataFrame:
    """FO missions whose planners believe a wrong spread rate: success (Wilson 95 %), completion, FER."""
    pat = r"^belief-f([\d.]+)-(homogeneous|heterogeneous)-(\d+)$"
    groups = df["instance_group"].astype(str)
    b = df[groups.str.match(pat)].copy()
    if b.empty:
        return pd.DataFrame()
    parts = b["instance_group"].str.extract(pat)
    b["factor"], b["team"], b["nf"] = parts[0].astype(float), parts[1], parts[2].astype(int)
    rows = []
    for (team, n, m, f), g in b.groupby(["team", "nf", "method", "factor"], sort=True):
        k = int(g["ok"].sum())
        lo, hi = wilson(k, len(g))
        good = g[g["ok"]]
        rows.append({"team": team, "n_fires": int(n), "method": m, "factor": float(f),
                     "runs": len(g), "success_pct": 100.0 * k / len(g), "ci95_low": lo,
                     "ci95_high": hi,
                     "completion_min": float(good["completion_time"].mean()) / 60.0 if len(good) else np.nan,
                     "fer": float(good["fer"].mean()) if len(good) else np.nan})
    out = pd.DataFrame(rows)
    return sort_rows(out, ["team", "n_fires", "method", "factor"])


def write(page: Page) -> list[str]:
    """``paper_belief.csv``, the figure and the success table per factor."""
    t = belief_table(page.df)
    if t.empty:
        return []
    page.csv(t, "paper_belief.csv")

    def draw() -> object:
        from analysis.plots.plot_belief_grid import plot_belief_grid

        return plot_belief_grid(t, spread=page.spread)

    page.figure("paper_belief.png", draw, dpi=100)
    pv = t.assign(cell=t["success_pct"].map(lambda x: f"{x:.0f}")).pivot_table(
        index=["team", "n_fires", "method"], columns="factor", values="cell",
        aggfunc="first").reset_index()
    pv.columns = [f"x{c:g}" if isinstance(c, float) else str(c) for c in pv.columns]
    return ["## Robustness: planners that believe a wrong spread rate", "",
            f"FO missions (set 0, the world's rate {page.spread} m/s) whose planner is given the instance "
            "with every fire at `factor x` the true rate (`simulate(belief_spread_rate=...)`): it "
            "plans with wrong deadlines and quench times, the world burns at the true rate. "
            f"{int(t['runs'].min())} runs per point; success % per factor:", "",
            to_markdown(pv, 0), "", "![robustness](paper_belief.png)", ""]


def sizes(study: Study) -> dict[str, int]:
    """Runs per point: ``3 runs // 10``."""
    return {"belief": max(3 * study.runs // 10, 1)}


def tasks(study: Study) -> list[Task]:
    """The robustness missions (of the methods among :data:`SWEEP_METHODS`)."""
    sweep_m = [m for m in SWEEP_METHODS if m in study.methods]
    if study.counts["belief"] <= 0 or not sweep_m:
        return []
    return belief_tasks(study.counts["belief"], spread_rate=study.spread_rate, methods=sweep_m)


SECTION = Section("belief", write, tasks, sizes)
