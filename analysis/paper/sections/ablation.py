"""The DPMC ablation section: CREDS with one factor of its path cost alone, paired against both."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import pandas as pd

from analysis.campaign import Task, make_task
from analysis.report import to_markdown
from analysis.stats import wilson
from instances import generators

from ..constants import MISSION, OBS, TEAMS
from ..frames import sort_rows, split_group
from ..paired import paired_row
from ..section import Page, Section, Study
from ..tasks import paper_options, spread_rate_of

#: DPMC ablations: ``creds`` with one factor of the cost alone ("dpmc" = both = the creds rows).
ABLATION_COSTS = ("slack", "sum_start")
ABLATION_FIRES = (20, 25)


def ablation_tasks(runs: int, *, spread_rate: float | None = None, set_seed: int = 0,
                   costs: Sequence[str] = ABLATION_COSTS,
                   fires: Sequence[int] = ABLATION_FIRES) -> list[Task]:
    """CREDS with one DPMC factor alone (FO and PO); group ``abl-<cost>-<team>-<FO|PO>-<n>``."""
    sr = spread_rate_of(spread_rate)
    tasks = []
    for team in TEAMS:
        for n in fires:
            for k in range(runs):
                inst = generators.paper(n, team, run=k, set_seed=set_seed, spread_rate=sr)
                for tag, obs in OBS.items():
                    for c in costs:
                        tasks.append(make_task(inst, "creds", kind="mission", seed=k,
                                               group=f"abl-{c}-{team}-{tag}-{n}", observability=obs,
                                               options=dict(paper_options(inst.n_uavs), cost=c),
                                               mission=MISSION[tag]))
    return tasks


def ablation_table(df: pd.DataFrame) -> pd.DataFrame:
    """DPMC's factors alone against both (the ``creds`` rows), on the same missions.

    Per (obs, team, fires) and cost: runs, success % (Wilson 95 %), the
    share of missions whose planner calls all converged within the cap, mean
    completion time and FER of the successful missions, and the paired
    statistics against ``dpmc`` (:func:`_paired_row`, ``a`` = the ablation).
    """
    groups = df["instance_group"].astype(str)
    ab = df[groups.str.match(r"^abl-[a-z_]+-(homogeneous|heterogeneous)-(FO|PO)-\d+$")].copy()
    if ab.empty:
        return pd.DataFrame()
    parts = ab["instance_group"].str.extract(r"^abl-([a-z_]+)-(\w+)-(FO|PO)-(\d+)$")
    ab["cost"], ab["team"], ab["obs"], ab["nf"] = parts[0], parts[1], parts[2], parts[3].astype(int)
    main = split_group(df)
    main = main[main["method"] == "creds"]
    rows = []
    for (obs, team, n), g in ab.groupby(["obs", "team", "nf"], sort=True):
        ref = main[(main["team"] == team) & (main["obs"] == obs) & (main["nf"] == n)]
        ref = ref[ref["seed"].isin(set(g["seed"]))]
        for cost, sub in [("dpmc", ref), *((c, x) for c, x in g.groupby("cost", sort=True))]:
            good = sub[sub["ok"]]
            lo, hi = wilson(int(sub["ok"].sum()), len(sub))
            rec: dict[str, Any] = {
                "obs": obs, "team": team, "n_fires": int(n), "cost": cost, "runs": len(sub),
                "success %": 100.0 * float(sub["ok"].mean()) if len(sub) else math.nan,
                "95% CI": f"{lo:.0f}-{hi:.0f}",
                "converged %": (100.0 * float(sub["converged"].dropna().astype(bool).mean())
                                if sub["converged"].notna().any() else math.nan),
                "completion (min)": float(good["completion_time"].mean()) / 60.0 if len(good) else math.nan,
                "FER": float(good["fer"].mean()) if len(good) else math.nan}
            if cost != "dpmc":
                pr = paired_row(sub, ref)
                rec.update({"b (alone only)": pr.get("b (a only)"), "c (dpmc only)": pr.get("c (b only)"),
                            "p McNemar": pr.get("p McNemar"),
                            "p completion (Wilcoxon)": pr.get("p completion (Wilcoxon)")})
            rows.append(rec)
    out = pd.DataFrame(rows)
    return sort_rows(out, ["obs", "team", "n_fires"])


def write(page: Page) -> list[str]:
    """``paper_ablation.csv`` and its table."""
    t = ablation_table(page.df)
    if t.empty:
        return []
    page.csv(t, "paper_ablation.csv")
    return ["## Ablation of DPMC", "",
            "CREDS with its path cost's deadline-slack factor alone (`cost=slack`), its start-time "
            "factor alone (`cost=sum_start`) and both (`dpmc`, the CREDS rows of the main study, "
            "restricted to the same runs); FO and PO (D_i). `converged %`: missions whose planner "
            "calls all converged within the 3m cap. Paired against `dpmc` on the same "
            "missions (McNemar on success, Wilcoxon on completion time of the missions both saved).",
            "", to_markdown(t, 3), ""]


def sizes(study: Study) -> dict[str, int]:
    """Runs per cell of the ablations: ``3 runs // 10``."""
    return {"ablation": max(3 * study.runs // 10, 1)}


def tasks(study: Study) -> list[Task]:
    """The ablations' missions (none without ``creds`` among the methods)."""
    if "creds" not in study.methods or study.counts["ablation"] <= 0:
        return []
    return ablation_tasks(study.counts["ablation"], spread_rate=study.spread_rate)


SECTION = Section("ablation", write, tasks, sizes)
